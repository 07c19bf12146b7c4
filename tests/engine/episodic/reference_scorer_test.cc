// Hand-computed cases of DESIGN section 5. Expected values are derived in the comments from the
// formula, not read back from the implementation.
#include <gtest/gtest.h>

#include <cmath>

#include "ella/engine/episodic/retrieval.h"
#include "engine_fixture.h"

namespace ella::engine {
namespace {

using ::ella::testing::kHour;

ScoringCandidate At(uint64_t id, double x, double y, TimeMicros last_access) {
  ScoringCandidate c;
  c.event_id = id;
  c.location = Vec3{x, y, 0.0};
  c.last_accessed_at = last_access;
  return c;
}

std::vector<uint64_t> Ids(const Ranking& ranking) {
  std::vector<uint64_t> ids;
  for (const RankedCandidate& r : ranking.top) ids.push_back(r.scored.event.event_id);
  return ids;
}

ScoringQuery QueryAt(double x, double y, TimeMicros time, uint32_t k = 10) {
  ScoringQuery q;
  q.location = Vec3{x, y, 0.0};
  q.time = time;
  q.top_k = k;
  return q;
}

TEST(ReferenceScorerTest, ProximityAndRecencyMatchTheFormula) {
  // epsilon = 1 m, lambda = 1 / h, t_q = 10 h, query at the origin.
  //   e1 at distance 0, accessed at 10 h: proximity 1,   recency 1
  //   e2 at distance 5, accessed at  9 h: proximity 1/6, recency e^-1
  //   e3 at distance 1, accessed at  8 h: proximity 1/2, recency e^-2
  const std::vector<ScoringCandidate> c = {At(1, 0, 0, 10 * kHour), At(2, 3, 4, 9 * kHour),
                                           At(3, 1, 0, 8 * kHour)};
  const absl::StatusOr<Ranking> r = ScoreReference(QueryAt(0, 0, 10 * kHour), c);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->proximity_used);
  EXPECT_FALSE(r->relevance_used);
  // Normalised proximity: e1 1, e2 0, e3 (1/2 - 1/6) / (5/6) = 0.4.
  // Normalised recency:   e1 1, e2 (e^-1 - e^-2) / (1 - e^-2), e3 0.
  // Scores: e1 1, e3 0.2, e2 ((e^-1 - e^-2) / (1 - e^-2)) / 2 = 0.1345.
  ASSERT_EQ(Ids(*r), (std::vector<uint64_t>{1, 3, 2}));
  const ScoredEvent& e1 = r->top[0].scored;
  const ScoredEvent& e3 = r->top[1].scored;
  const ScoredEvent& e2 = r->top[2].scored;
  EXPECT_DOUBLE_EQ(e1.score, 1.0);
  EXPECT_NEAR(e3.proximity, 0.5, 1e-12);
  EXPECT_NEAR(e3.proximity_normalized, 0.4, 1e-12);
  EXPECT_NEAR(e3.score, 0.2, 1e-12);
  EXPECT_NEAR(e2.proximity, 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(e2.recency, std::exp(-1.0), 1e-12);
  const double e2_recency_norm = (std::exp(-1.0) - std::exp(-2.0)) / (1.0 - std::exp(-2.0));
  EXPECT_NEAR(e2.recency_normalized, e2_recency_norm, 1e-12);
  EXPECT_NEAR(e2.score, e2_recency_norm / 2.0, 1e-12);
}

TEST(ReferenceScorerTest, EqualExtremesNormaliseToOneHalfAndTiesGoToNewerIds) {
  const std::vector<ScoringCandidate> c = {At(4, 5, 5, kHour), At(9, 5, 5, kHour),
                                           At(7, 5, 5, kHour)};
  const absl::StatusOr<Ranking> r = ScoreReference(QueryAt(0, 0, 2 * kHour), c);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(Ids(*r), (std::vector<uint64_t>{9, 7, 4}));
  for (const RankedCandidate& rc : r->top) {
    EXPECT_EQ(rc.scored.proximity_normalized, 0.5);
    EXPECT_EQ(rc.scored.recency_normalized, 0.5);
    EXPECT_EQ(rc.scored.score, 0.5);
  }
}

TEST(ReferenceScorerTest, RelevanceAveragesOnlyTheModalitiesBothSidesHave) {
  const std::vector<float> qt = {1, 0}, qi = {1, 0};
  const std::vector<float> e1t = {1, 0}, e1i = {0, 1};  // cos 1 and 0 -> mean 0.5
  const std::vector<float> e2t = {1, 1};                // no image: cos 1/sqrt(2) alone
  ScoringCandidate e1 = At(1, 0, 0, 0), e2 = At(2, 0, 0, 0), e3 = At(3, 0, 0, 0);
  e1.text_embedding = e1t;
  e1.image_embedding = e1i;
  e2.text_embedding = e2t;
  // e3 has no embedding at all: relevance 0.
  ScoringQuery q;
  q.time = 0;
  q.text_embedding = qt;
  q.image_embedding = qi;
  const absl::StatusOr<Ranking> r = ScoreReference(q, std::vector{e1, e2, e3});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->proximity_used);
  EXPECT_TRUE(r->relevance_used);
  ASSERT_EQ(Ids(*r), (std::vector<uint64_t>{2, 1, 3}));
  EXPECT_NEAR(r->top[0].scored.relevance, 1.0 / std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(r->top[1].scored.relevance, 0.5, 1e-12);
  EXPECT_EQ(r->top[2].scored.relevance, 0.0);
  // Recency is equal everywhere (0.5 normalised); relevance normalised over [0, 1/sqrt 2].
  EXPECT_NEAR(r->top[1].scored.relevance_normalized, 0.5 * std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(r->top[1].scored.score, (0.5 * std::sqrt(2.0) + 0.5) / 2.0, 1e-7);
}

TEST(ReferenceScorerTest, TextOnlyQueryIgnoresEventImages) {
  const std::vector<float> q = {0, 1}, t = {0, 1}, i = {1, 0};
  ScoringCandidate e = At(1, 0, 0, 0);
  e.text_embedding = t;
  e.image_embedding = i;
  ScoringQuery query;
  query.text_embedding = q;
  const absl::StatusOr<Ranking> r = ScoreReference(query, std::vector{e});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->top[0].scored.relevance, 1.0, 1e-12);
}

TEST(ReferenceScorerTest, WithoutLocationProximityIsLeftOut) {
  ScoringQuery q;
  q.time = 10 * kHour;
  const std::vector<ScoringCandidate> c = {At(1, 0, 0, 9 * kHour), At(2, 100, 0, 10 * kHour)};
  const absl::StatusOr<Ranking> r = ScoreReference(q, c);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->proximity_used);
  EXPECT_EQ(Ids(*r), (std::vector<uint64_t>{2, 1}));  // recency alone decides
  EXPECT_EQ(r->top[0].scored.score, 1.0);
  EXPECT_EQ(r->top[1].scored.score, 0.0);
  EXPECT_EQ(r->top[0].scored.proximity, 0.0);
}

TEST(ReferenceScorerTest, EventWithoutLocationIsInfinitelyFar) {
  ScoringCandidate nowhere = At(2, 0, 0, 0);
  nowhere.location.reset();
  const absl::StatusOr<Ranking> r =
      ScoreReference(QueryAt(0, 0, 0), std::vector{At(1, 1000, 0, 0), nowhere});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(Ids(*r), (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(r->top[1].scored.proximity, 0.0);
}

TEST(ReferenceScorerTest, WeightsMakeAWeightedMean) {
  // Two events: e1 near and old, e2 far and fresh. Normalised: e1 (prox 1, rec 0),
  // e2 (prox 0, rec 1). With weights proximity 2, recency 1: e1 2/3, e2 1/3.
  const std::vector<ScoringCandidate> c = {At(1, 0, 0, 0), At(2, 50, 0, 5 * kHour)};
  ScoringQuery q = QueryAt(0, 0, 5 * kHour);
  q.params.proximity_weight = 2.0;
  q.params.recency_weight = 1.0;
  absl::StatusOr<Ranking> r = ScoreReference(q, c);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(Ids(*r), (std::vector<uint64_t>{1, 2}));
  EXPECT_NEAR(r->top[0].scored.score, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r->top[1].scored.score, 1.0 / 3.0, 1e-12);

  q.params.proximity_weight = 0.0;  // recency alone now
  r = ScoreReference(q, c);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(Ids(*r), (std::vector<uint64_t>{2, 1}));
}

TEST(ReferenceScorerTest, ZeroWeightOnEveryPresentCriterionIsAnError) {
  ScoringQuery q;  // no location, no content: only recency is present
  q.params.recency_weight = 0.0;
  const absl::StatusOr<Ranking> r = ScoreReference(q, std::vector{At(1, 0, 0, 0)});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("weights"), absl::string_view::npos);
}

TEST(ReferenceScorerTest, EpsilonAndDecayAreParameters) {
  ScoringQuery q = QueryAt(0, 0, 2 * kHour);
  q.params.epsilon_m = 0.5;
  q.params.recency_decay_per_hour = 0.25;
  const absl::StatusOr<Ranking> r = ScoreReference(q, std::vector{At(1, 1.5, 0, 0)});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->top[0].scored.proximity, 1.0 / 2.0, 1e-12);     // 1 / (1.5 + 0.5)
  EXPECT_NEAR(r->top[0].scored.recency, std::exp(-0.5), 1e-12);  // exp(-0.25 * 2)
}

TEST(ReferenceScorerTest, AccessAfterTheQueryTimeCountsAsJustAccessed) {
  const absl::StatusOr<Ranking> r =
      ScoreReference(QueryAt(0, 0, kHour), std::vector{At(1, 0, 0, 5 * kHour)});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->top[0].scored.recency, 1.0);
}

TEST(ReferenceScorerTest, ReturnsAtMostTopK) {
  std::vector<ScoringCandidate> c;
  for (uint64_t i = 1; i <= 20; ++i) c.push_back(At(i, static_cast<double>(i), 0, 0));
  const absl::StatusOr<Ranking> r = ScoreReference(QueryAt(0, 0, 0, 3), c);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(Ids(*r), (std::vector<uint64_t>{1, 2, 3}));
  EXPECT_EQ(r->top[1].index, 1u);  // index into the candidate span
  EXPECT_TRUE(ScoreReference(QueryAt(0, 0, 0), std::vector<ScoringCandidate>{})->top.empty());
}

}  // namespace
}  // namespace ella::engine
