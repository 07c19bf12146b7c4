#include "nearest_word.h"

#include <algorithm>

namespace ella::cli {
namespace {

/// Edits (insert, delete, substitute, swap two neighbours) that turn a into b: "rnu" is one
/// swap from "run".
size_t EditDistance(absl::string_view a, absl::string_view b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                          d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

std::optional<std::string> NearestWord(absl::string_view typed,
                                       const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  size_t best_distance = SIZE_MAX;
  for (const std::string& candidate : candidates) {
    const size_t d = EditDistance(typed, candidate);
    // A prefix ("agen" for "agents") is as good as a near miss.
    const bool prefix = !typed.empty() && absl::string_view(candidate).substr(0, typed.size()) == typed;
    const size_t score = prefix ? 1 : d;
    if (score < best_distance) best_distance = score, best = candidate;
  }
  if (!best) return std::nullopt;
  const size_t longest = std::max(typed.size(), best->size());
  if (best_distance * 3 > longest) return std::nullopt;
  return best;
}

bool IsHelpWord(absl::string_view word) {
  return word == "-h" || word == "--help" || word == "-help";
}

}  // namespace ella::cli
