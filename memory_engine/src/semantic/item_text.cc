#include "semantic/item_text.h"

#include <cctype>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace ella::engine {

absl::string_view IndefiniteArticle(absl::string_view word) {
  if (word.empty()) return "a";
  switch (std::tolower(static_cast<unsigned char>(word[0]))) {
    case 'a':
    case 'e':
    case 'i':
    case 'o':
    case 'u':
      return "an";
    default:
      return "a";
  }
}

std::string DerivedItemText(absl::string_view subject, absl::string_view predicate,
                            absl::string_view object) {
  // Predicates that name a relation rather than a verb read with "is"; the seed importer's
  // predicates among them.
  if (predicate == "member_of") return absl::StrCat(subject, " is a member of ", object, ".");
  if (predicate == "located_in") return absl::StrCat(subject, " is in ", object, ".");
  if (predicate == "place_type") {
    return absl::StrCat(subject, " is ", IndefiniteArticle(object), " ", object, " place.");
  }
  if (predicate == "part_of") return absl::StrCat(subject, " is part of ", object, ".");
  return absl::StrCat(subject, " ", absl::StrReplaceAll(predicate, {{"_", " "}}), " ", object, ".");
}

}  // namespace ella::engine
