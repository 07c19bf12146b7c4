#pragma once

// ella-bench --relevance: how well a text embedder ranks what a query is about, on a set of
// everyday community queries (tests/data/relevance).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace ella::tools::bench {

/// One query of the set, with the sentences it is about and some that only look alike.
struct RelevanceQuery {
  std::string id;     ///< "food-007"
  std::string topic;  ///< places, food, work, hobbies, events or people
  std::string query;
  std::vector<std::string> relevant, distractors;
};

/// Reads a JSON-lines set; INVALID_ARGUMENT naming the line for a malformed query (no
/// relevant sentence or no distractor, a repeated id, a sentence both relevant and not).
absl::StatusOr<std::vector<RelevanceQuery>> LoadRelevanceSet(const std::string& path);

struct RelevanceScore {
  size_t queries = 0;
  double recall_at_10 = 0;  ///< mean share of a query's relevant sentences in its top 10
  double mrr = 0;           ///< mean of 1 / rank of the first relevant sentence
};

struct RelevanceResult {
  size_t documents = 0;  ///< distinct sentences ranked for every query
  RelevanceScore all;
  std::map<std::string, RelevanceScore> by_topic;
};

/// Embeds every sentence of the set once, then ranks all of them for each query by cosine
/// (ties in the sentences' order). An empty vector scores 0 against everything.
RelevanceResult EvaluateEmbedder(const std::vector<RelevanceQuery>& set,
                                 const std::function<std::vector<float>(absl::string_view)>& embed);

}  // namespace ella::tools::bench
