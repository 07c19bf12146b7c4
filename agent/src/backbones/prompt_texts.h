#pragma once

#include <optional>

#include "absl/strings/string_view.h"

namespace ella::agent {

/// The text of agent/prompts/NAME.txt, compiled into the library (prompt_texts.cc is generated
/// from the files at configure time); nothing for an unknown name.
std::optional<absl::string_view> PromptText(absl::string_view name);

}  // namespace ella::agent
