// The relevance set of tests/data is well formed, and the evaluation's metrics are right on
// embedders whose answers are known.
#include "relevance_runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "ella/engine/core/text_embedder.h"
#include "temp_dir.h"

namespace ella::tools::bench {
namespace {

using ::ella::testing::TempDir;

TEST(RelevanceSetTest, TheCommunitySetIsWellFormedAndCoversEveryTopic) {
  absl::StatusOr<std::vector<RelevanceQuery>> set = LoadRelevanceSet(ELLA_RELEVANCE_SET);
  ASSERT_TRUE(set.ok()) << set.status();
  EXPECT_GE(set->size(), 200u);
  std::set<std::string> topics;
  for (const RelevanceQuery& q : *set) topics.insert(q.topic);
  EXPECT_EQ(topics,
            (std::set<std::string>{"events", "food", "hobbies", "people", "places", "work"}));
  // The built-in embedder runs on all of it.
  const engine::HashedTextEmbedder hashed(engine::kDefaultTextDim);
  const RelevanceResult r =
      EvaluateEmbedder(*set, [&](absl::string_view t) { return hashed.Embed(t); });
  EXPECT_EQ(r.all.queries, set->size());
  EXPECT_GE(r.all.recall_at_10, 0.0);
  EXPECT_LE(r.all.recall_at_10, 1.0);
  EXPECT_GT(r.all.mrr, 0.0);
  EXPECT_LE(r.all.mrr, 1.0);
}

TEST(RelevanceSetTest, MalformedLinesAreNamed) {
  TempDir dir;
  const std::string path = dir.Sub("bad.jsonl");
  std::ofstream(path)
      << R"({"id":"a","topic":"food","query":"q","relevant":["x"],"distractors":["y"]})"
      << "\n"
      << R"({"id":"b","topic":"food","query":"q","relevant":["x"],"distractors":["x"]})"
      << "\n";
  absl::StatusOr<std::vector<RelevanceQuery>> set = LoadRelevanceSet(path);
  EXPECT_EQ(set.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(set.status().message().find("line 2"), std::string::npos) << set.status();
}

TEST(RelevanceEvaluationTest, RecallAndReciprocalRankOfKnownRankings) {
  // Two queries, one relevant sentence each. "Topic" embedder: a sentence is the unit vector of
  // its first word, so a query finds exactly the sentences that begin with its word.
  const std::vector<RelevanceQuery> set = {
      {"1", "food", "bread", {"bread is baked"}, {"paint is wet"}},
      {"2", "places", "paint", {"paint the door"}, {"bread again"}}};
  const auto first_word = [](absl::string_view text) {
    std::vector<float> v(2, 0.0f);
    if (text.rfind("bread", 0) == 0) v[0] = 1;
    if (text.rfind("paint", 0) == 0) v[1] = 1;
    return v;
  };
  const RelevanceResult r = EvaluateEmbedder(set, first_word);
  EXPECT_EQ(r.documents, 4u);
  EXPECT_DOUBLE_EQ(r.all.recall_at_10, 1.0);
  // "bread": "bread is baked" and "bread again" tie, the relevant one first in the set's
  // order (rank 1). "paint": "paint is wet" comes before "paint the door" (rank 2).
  EXPECT_DOUBLE_EQ(r.by_topic.at("food").mrr, 1.0);
  EXPECT_DOUBLE_EQ(r.by_topic.at("places").mrr, 0.5);
  EXPECT_DOUBLE_EQ(r.all.mrr, 0.75);
}

}  // namespace
}  // namespace ella::tools::bench
