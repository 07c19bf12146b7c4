#pragma once

// Names as semantic memory keys them. "Old Cafe", "old  cafe" and "Old Cafe." are one node: the
// key is the name's words (runs of letters and digits, ASCII lower-cased, any non-ASCII byte
// counted as a letter so UTF-8 names survive) joined by single spaces.
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace ella::engine {

/// The words of `text`, lower-cased.
std::vector<std::string> NameWords(absl::string_view text);

/// The normalised key of a name; empty when it has no letters or digits.
std::string NameKey(absl::string_view name);

/// Longest names a mention search looks for, in words.
inline constexpr size_t kMaxNameWords = 8;

/// One name found in a text: its key and the words it covered.
struct NameMention {
  std::string key;
  size_t first_word = 0;
  size_t word_count = 0;
};

/// The keys (as `is_key` accepts them) mentioned in `text`, longest match first at each
/// position, without overlaps, in text order.
template <typename IsKey>
std::vector<NameMention> FindMentions(const std::vector<std::string>& words, IsKey is_key) {
  std::vector<NameMention> found;
  size_t i = 0;
  while (i < words.size()) {
    size_t matched = 0;
    std::string key;
    const size_t longest = std::min(kMaxNameWords, words.size() - i);
    for (size_t n = longest; n >= 1 && matched == 0; --n) {
      std::string candidate = words[i];
      for (size_t j = 1; j < n; ++j) candidate.append(" ").append(words[i + j]);
      if (is_key(candidate)) {
        matched = n;
        key = std::move(candidate);
      }
    }
    if (matched == 0) {
      ++i;
      continue;
    }
    found.push_back(NameMention{std::move(key), i, matched});
    i += matched;
  }
  return found;
}

}  // namespace ella::engine
