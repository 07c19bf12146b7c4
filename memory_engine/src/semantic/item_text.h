#pragma once

#include <string>

#include "absl/strings/string_view.h"

namespace ella::engine {

/// The sentence a knowledge item stands for when it comes without text, e.g. "Bob is a member
/// of Red Team." for (Bob, member_of, Red Team). AddKnowledge and seed import derive texts the
/// same way, so the same fact always reads (and embeds) the same.
std::string DerivedItemText(absl::string_view subject, absl::string_view predicate,
                            absl::string_view object);

/// "a" or "an" before `word` (by its first letter; enough for place types and common nouns).
absl::string_view IndefiniteArticle(absl::string_view word);

}  // namespace ella::engine
