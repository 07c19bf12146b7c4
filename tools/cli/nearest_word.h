#pragma once

#include <optional>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace ella::cli {

/// The candidate closest to `typed` by edit distance, if it is close enough to be what was
/// meant (at most a third of the longer word's letters differ): for "did you mean ...?".
std::optional<std::string> NearestWord(absl::string_view typed,
                                       const std::vector<std::string>& candidates);

/// True for the words that ask for help anywhere on a command line: -h, --help, -help.
bool IsHelpWord(absl::string_view word);

}  // namespace ella::cli
