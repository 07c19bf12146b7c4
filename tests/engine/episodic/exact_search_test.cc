// Exact mode against the reference scorer on randomised stores built to be hard: duplicate
// vectors, locations and times (ties), clustered locations, missing locations, texts and images,
// tombstones and compaction, touched events, filters and every combination of weights.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "ella/engine/episodic/episodic_store.h"
#include "engine_fixture.h"

namespace ella::engine {
namespace {

using ::ella::testing::EngineTest;
using ::ella::testing::kDay1;
using ::ella::testing::kHour;

constexpr uint32_t kTextDim = 48;  // not a multiple of the 64-dimension code blocks
constexpr uint32_t kImageDim = 20;
constexpr int kPlaces = 6;
const char* const kKinds[] = {"observation", "conversation", "plan"};
const char* const kNames[] = {"Alice", "Bob", "Carol", "Dan", "Eve"};

class ExactSearchTest : public EngineTest {
 protected:
  void SetUp() override {
    EngineTest::SetUp();
    CreateAgent("ella", EmbeddingSpec{"test-text", kTextDim, "test-image", kImageDim});
    std::normal_distribution<float> gauss;
    for (int p = 0; p < kPlaces; ++p) {
      centres_.push_back(Vec3{rng_() % 200 * 1.0, rng_() % 200 * 1.0, 0.0});
      text_centroids_.push_back(Gaussian(kTextDim));
      image_centroids_.push_back(Gaussian(kImageDim));
    }
  }

  std::vector<float> Gaussian(uint32_t dim) {
    std::normal_distribution<float> gauss;
    std::vector<float> v(dim);
    for (float& x : v) x = gauss(rng_);
    return v;
  }
  std::vector<float> Around(const std::vector<float>& centroid, float noise) {
    std::normal_distribution<float> gauss(0.0f, noise);
    std::vector<float> v = centroid;
    for (float& x : v) x += gauss(rng_);
    return v;
  }
  bool Chance(double p) { return std::bernoulli_distribution(p)(rng_); }
  size_t Pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  /// Adds `count` events in batches and remembers them for duplicating and querying.
  void AddEvents(size_t count) {
    std::vector<Event> batch;
    for (size_t i = 0; i < count; ++i) {
      if (!Chance(0.2)) now_ += static_cast<TimeMicros>(Pick(30) + 1) * 1000000;  // ties in time
      Event e;
      e.created_at = now_;
      const int place = static_cast<int>(Pick(kPlaces));
      e.place = "Place " + std::to_string(place);
      e.kind = kKinds[Pick(3)];
      for (const char* name : kNames) {
        if (Chance(0.25)) e.names.push_back(name);
      }
      if (!Chance(0.1)) {
        const Vec3& c = centres_[place];
        e.location =
            Chance(0.2) ? c
                        : Vec3{c.x + Pick(50) * 0.1, c.y - Pick(50) * 0.1, Chance(0.1) ? 3.0 : 0.0};
      }
      if (!stored_text_.empty() && Chance(0.05)) {
        e.text_embedding = stored_text_[Pick(stored_text_.size())];  // exact duplicate
      } else if (!Chance(0.08)) {
        e.text_embedding = Around(text_centroids_[place], Chance(0.5) ? 0.3f : 1.5f);
      }
      if (Chance(0.6)) {
        e.image_embedding = !stored_image_.empty() && Chance(0.05)
                                ? stored_image_[Pick(stored_image_.size())]
                                : Around(image_centroids_[place], 0.8f);
      }
      if (!e.text_embedding.empty()) stored_text_.push_back(e.text_embedding);
      if (!e.image_embedding.empty()) stored_image_.push_back(e.image_embedding);
      if (e.location) stored_locations_.push_back(*e.location);
      batch.push_back(std::move(e));
      if (batch.size() == 500 || i + 1 == count) {
        absl::StatusOr<std::vector<uint64_t>> ids =
            engine_->episodic().AddEvents("ella", std::move(batch));
        ASSERT_TRUE(ids.ok()) << ids.status();
        ids_.insert(ids_.end(), ids->begin(), ids->end());
        batch.clear();
      }
    }
  }

  void DeleteSome(size_t count) {
    // Deleting a missing event is NOT_FOUND: ids already deleted (or picked twice) are skipped.
    std::vector<uint64_t> doomed;
    for (size_t i = 0; i < count; ++i) {
      const uint64_t id = ids_[Pick(ids_.size())];
      if (deleted_.insert(id).second) doomed.push_back(id);
    }
    for (size_t start = 0; start < doomed.size(); start += 1000) {
      const std::span<const uint64_t> part(doomed.data() + start,
                                           std::min<size_t>(1000, doomed.size() - start));
      ASSERT_TRUE(engine_->episodic().DeleteEvents("ella", part).ok());
    }
  }

  RetrievalQuery RandomQuery() {
    RetrievalQuery q;
    q.time =
        now_ - static_cast<TimeMicros>(Pick(4)) * kHour + static_cast<TimeMicros>(Pick(3)) * kHour;
    if (!Chance(0.2)) {
      q.location = !stored_locations_.empty() && Chance(0.3)
                       ? stored_locations_[Pick(stored_locations_.size())]
                       : Vec3{Pick(200) * 1.0, Pick(200) * 1.0, 0.0};
    }
    const int place = static_cast<int>(Pick(kPlaces));
    const int content = static_cast<int>(Pick(6));
    if (content == 1 || content == 3) {
      q.text_embedding = Chance(0.3) ? stored_text_[Pick(stored_text_.size())]
                                     : Around(text_centroids_[place], 0.5f);
    }
    if (content == 2 || content == 3) {
      q.image_embedding = Chance(0.3) ? stored_image_[Pick(stored_image_.size())]
                                      : Around(image_centroids_[place], 0.5f);
    }
    if (content == 4) q.text_embedding = Gaussian(kTextDim);  // unrelated to everything
    if (content == 5) {
      q.text_embedding = Gaussian(kTextDim);
      q.image_embedding = Gaussian(kImageDim);
    }
    q.top_k = static_cast<uint32_t>(Chance(0.1) ? 1 + Pick(600) : 1 + Pick(20));
    const double weights[] = {0.0, 0.5, 1.0, 3.0};
    q.params.proximity_weight = weights[Pick(4)];
    q.params.relevance_weight = weights[Pick(4)];
    q.params.recency_weight = weights[Pick(4)];
    const double epsilons[] = {1.0, 0.1, 5.0};
    // 1000 per hour: recency of older events underflows to subnormals and to exactly 0.
    const double decays[] = {1.0, 0.01, 10.0, 1000.0};
    q.params.epsilon_m = epsilons[Pick(3)];
    q.params.recency_decay_per_hour = decays[Pick(4)];
    if (Chance(0.25)) {
      q.filter.places = {"Place " + std::to_string(Pick(kPlaces)), "Nowhere"};
      if (Chance(0.5)) q.filter.places.push_back("Place " + std::to_string(Pick(kPlaces)));
    }
    if (Chance(0.2)) q.filter.kinds = {kKinds[Pick(3)]};
    if (Chance(0.2)) q.filter.names = {kNames[Pick(5)], kNames[Pick(5)]};
    if (Chance(0.2)) {
      q.filter.created.created_after = kDay1 + static_cast<TimeMicros>(Pick(20000)) * 1000000;
      if (Chance(0.5)) q.filter.created.created_before = *q.filter.created.created_after + kHour;
    }
    if (Chance(0.02)) q.filter.kinds = {"unknown kind"};
    q.read_only = true;
    return q;
  }

  /// Runs `q` in exact mode and with the reference scorer and checks they agree.
  void ExpectSameAsReference(RetrievalQuery q, int query_number) {
    SCOPED_TRACE(::testing::Message() << "query " << query_number);
    q.mode = RetrievalMode::kReference;
    const bool read_only = q.read_only;
    q.read_only = true;  // the exact run, second, may touch
    absl::StatusOr<RetrievalResult> reference = engine_->episodic().Retrieve("ella", q);
    q.mode = RetrievalMode::kExact;
    q.read_only = read_only;
    absl::StatusOr<RetrievalResult> exact = engine_->episodic().Retrieve("ella", q);
    ASSERT_EQ(reference.status().code(), exact.status().code()) << exact.status();
    if (!reference.ok()) return;
    ASSERT_EQ(reference->candidates, exact->candidates);
    EXPECT_EQ(reference->proximity_used, exact->proximity_used);
    EXPECT_EQ(reference->relevance_used, exact->relevance_used);
    ASSERT_EQ(reference->results.size(), exact->results.size());
    for (size_t i = 0; i < exact->results.size(); ++i) {
      const ScoredEvent& r = reference->results[i];
      const ScoredEvent& e = exact->results[i];
      ASSERT_EQ(r.event.event_id, e.event.event_id) << "rank " << i;
      const auto close = [](double a, double b) {
        return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a));
      };
      EXPECT_TRUE(close(r.score, e.score)) << r.score << " vs " << e.score;
      EXPECT_TRUE(close(r.proximity, e.proximity));
      EXPECT_TRUE(close(r.relevance, e.relevance)) << r.relevance << " vs " << e.relevance;
      EXPECT_TRUE(close(r.recency, e.recency));
      EXPECT_TRUE(close(r.proximity_normalized, e.proximity_normalized));
      EXPECT_TRUE(close(r.relevance_normalized, e.relevance_normalized));
      EXPECT_TRUE(close(r.recency_normalized, e.recency_normalized));
      EXPECT_EQ(r.event.description, e.event.description);
      EXPECT_EQ(r.event.text_embedding, e.event.text_embedding);
    }
    // Exact mode must not read every full vector (unless the candidates are few).
    if (exact->candidates > 2000 && exact->relevance_used) {
      EXPECT_LT(exact->rescored, exact->candidates / 2);
    }
  }

  std::mt19937 rng_{20251201};
  std::set<uint64_t> deleted_;
  TimeMicros now_ = kDay1;
  std::vector<Vec3> centres_;
  std::vector<std::vector<float>> text_centroids_, image_centroids_;
  std::vector<std::vector<float>> stored_text_, stored_image_;
  std::vector<Vec3> stored_locations_;
  std::vector<uint64_t> ids_;
};

TEST_F(ExactSearchTest, MatchesTheReferenceOnRandomisedQueries) {
  AddEvents(6000);   // two chunks of the index
  DeleteSome(2200);  // enough tombstones to compact
  for (int i = 0; i < 1100; ++i) {
    RetrievalQuery q = RandomQuery();
    q.read_only = i % 7 != 0;  // some retrievals touch their results: recency changes
    ExpectSameAsReference(std::move(q), i);
    if (::testing::Test::HasFatalFailure()) return;
  }
  AddEvents(300);  // appends after compaction
  for (int i = 0; i < 100; ++i) ExpectSameAsReference(RandomQuery(), 2000 + i);
}

TEST_F(ExactSearchTest, IndexRebuiltAtStartUpGivesTheSameAnswers) {
  AddEvents(1500);
  DeleteSome(100);
  for (int i = 0; i < 20; ++i) {
    RetrievalQuery q = RandomQuery();
    q.read_only = false;
    ExpectSameAsReference(q, i);
  }
  Reopen();
  for (int i = 0; i < 150; ++i) ExpectSameAsReference(RandomQuery(), 100 + i);
}

TEST_F(ExactSearchTest, FiltersNeverReturnFewerThanKWhenKCandidatesExist) {
  AddEvents(3000);
  RetrievalQuery q = RandomQuery();
  q.filter = {};
  q.filter.places = {"Place 2"};
  q.filter.names = {"Eve"};
  q.top_k = 40;
  absl::StatusOr<RetrievalResult> result = engine_->episodic().Retrieve("ella", q);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GE(result->candidates, 40u);
  EXPECT_EQ(result->results.size(), 40u);
  for (const ScoredEvent& s : result->results) {
    EXPECT_EQ(s.event.place, "Place 2");
    EXPECT_NE(std::find(s.event.names.begin(), s.event.names.end(), "Eve"), s.event.names.end());
  }
}

}  // namespace
}  // namespace ella::engine

namespace ella::engine {
namespace {

TEST_F(ExactSearchTest, ApproximateModeFindsMostOfTheExactTopK) {
  AddEvents(6000);
  size_t hits = 0, wanted = 0;
  for (int i = 0; i < 100; ++i) {
    RetrievalQuery q = RandomQuery();
    q.filter = {};
    q.location = centres_[Pick(kPlaces)];
    q.top_k = 10;
    q.mode = RetrievalMode::kExact;
    absl::StatusOr<RetrievalResult> exact = engine_->episodic().Retrieve("ella", q);
    q.mode = RetrievalMode::kApproximate;
    absl::StatusOr<RetrievalResult> approximate = engine_->episodic().Retrieve("ella", q);
    ASSERT_EQ(exact.status().code(), approximate.status().code());
    if (!exact.ok()) continue;
    ASSERT_EQ(approximate->results.size(), exact->results.size());
    for (const ScoredEvent& e : exact->results) {
      for (const ScoredEvent& a : approximate->results)
        hits += a.event.event_id == e.event.event_id;
    }
    wanted += exact->results.size();
  }
  // The shortlist holds the events near the query and the recent ones: most of the top 10.
  EXPECT_GE(static_cast<double>(hits), 0.8 * static_cast<double>(wanted));
}

TEST_F(ExactSearchTest, ApproximateModeWithoutLocationOrWithANarrowFilterIsExact) {
  AddEvents(3000);
  for (int i = 0; i < 30; ++i) {
    RetrievalQuery q = RandomQuery();
    if (i % 2 == 0) {
      q.location.reset();
    } else {
      q.filter.created.created_after = now_ - 20 * 1000000;  // a handful of events
      q.top_k = 50;
    }
    q.mode = RetrievalMode::kApproximate;
    absl::StatusOr<RetrievalResult> approximate = engine_->episodic().Retrieve("ella", q);
    q.mode = RetrievalMode::kReference;
    absl::StatusOr<RetrievalResult> reference = engine_->episodic().Retrieve("ella", q);
    ASSERT_EQ(reference.status().code(), approximate.status().code());
    if (!reference.ok()) continue;
    ASSERT_EQ(reference->results.size(), approximate->results.size()) << "query " << i;
    for (size_t r = 0; r < reference->results.size(); ++r) {
      EXPECT_EQ(reference->results[r].event.event_id, approximate->results[r].event.event_id);
      EXPECT_DOUBLE_EQ(reference->results[r].score, approximate->results[r].score);
    }
  }
}

}  // namespace
}  // namespace ella::engine

namespace ella::engine {
namespace {

TEST_F(ExactSearchTest, AnInterruptedRetrievalStopsWithTheInterruptionsStatus) {
  AddEvents(3 * 4096);  // several index chunks: the check runs between them
  for (RetrievalMode mode :
       {RetrievalMode::kExact, RetrievalMode::kApproximate, RetrievalMode::kReference}) {
    RetrievalQuery q = RandomQuery();
    q.filter = {};
    q.location = centres_[0];
    q.mode = mode;
    int asked = 0;
    q.interrupted = [&asked] {
      return ++asked < 2 ? absl::OkStatus() : absl::DeadlineExceededError("late");
    };
    const absl::Status late = engine_->episodic().Retrieve("ella", q).status();
    EXPECT_EQ(late.code(), absl::StatusCode::kDeadlineExceeded) << static_cast<int>(mode);
    EXPECT_GE(asked, 2);
    q.interrupted = [] { return absl::CancelledError("gone"); };
    EXPECT_EQ(engine_->episodic().Retrieve("ella", q).status().code(),
              absl::StatusCode::kCancelled);
    q.interrupted = [] { return absl::OkStatus(); };
    EXPECT_TRUE(engine_->episodic().Retrieve("ella", q).ok());
  }
}

}  // namespace
}  // namespace ella::engine
