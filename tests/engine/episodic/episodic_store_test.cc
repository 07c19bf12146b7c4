#include "ella/engine/episodic/episodic_store.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ella/perception/image_descriptor.h"
#include "engine_fixture.h"
#include "test_images.h"

namespace ella::engine {
namespace {

using ::ella::testing::EngineTest;
using ::ella::testing::kDay1;
using ::ella::testing::kHour;
using ::ella::testing::MakeSceneImage;

void ExpectSameEvent(const Event& a, const Event& b) {
  EXPECT_EQ(a.event_id, b.event_id);
  EXPECT_EQ(a.created_at, b.created_at);
  EXPECT_EQ(a.last_accessed_at, b.last_accessed_at);
  ASSERT_EQ(a.location.has_value(), b.location.has_value());
  if (a.location) {
    EXPECT_EQ(a.location->x, b.location->x);
    EXPECT_EQ(a.location->y, b.location->y);
    EXPECT_EQ(a.location->z, b.location->z);
  }
  EXPECT_EQ(a.place, b.place);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.image, b.image);
  EXPECT_EQ(a.text_embedding, b.text_embedding);
  EXPECT_EQ(a.image_embedding, b.image_embedding);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.attributes, b.attributes);
}

class EpisodicStoreTest : public EngineTest {
 protected:
  void SetUp() override {
    limits_.max_events_per_batch = 50;
    limits_.max_top_k = 20;
    limits_.max_image_bytes = 64 << 10;
    EngineTest::SetUp();
    CreateAgent("alice");
  }

  EpisodicStore& store() { return engine_->episodic(); }

  std::vector<uint64_t> Add(std::vector<Event> events) {
    absl::StatusOr<std::vector<uint64_t>> ids = store().AddEvents("alice", std::move(events));
    EXPECT_TRUE(ids.ok()) << ids.status();
    return ids.ok() ? *ids : std::vector<uint64_t>{};
  }

  std::vector<Event> ListAll() {
    absl::StatusOr<EpisodicStore::ListPage> page = store().ListEvents("alice", {}, 0, 100000);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? page->events : std::vector<Event>{};
  }

  void ExpectInvalid(std::vector<Event> events, const std::string& field) {
    const absl::Status s = store().AddEvents("alice", std::move(events)).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
    EXPECT_NE(s.message().find(field), absl::string_view::npos) << s;
  }

  RetrievalQuery Query(TimeMicros at, uint32_t k = 10) {
    RetrievalQuery q;
    q.time = at;
    q.top_k = k;
    return q;
  }
};

TEST_F(EpisodicStoreTest, AddStoresEverythingAndEmbedsWhatIsMissing) {
  Event e = MakeEvent(kDay1, 10, 20, "Bob invited me to his party", "Cafe Lumiere");
  e.location->z = 1.5;
  e.names = {"Bob"};
  e.attributes = {{"mood", "happy"}};
  e.image = MakeSceneImage(64, 48, 0, 0, 255, 5, 30);
  const std::vector<uint64_t> ids = Add({e});
  ASSERT_EQ(ids, std::vector<uint64_t>{1});

  const absl::StatusOr<Event> got = store().GetEvent("alice", 1);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->last_accessed_at, kDay1);
  EXPECT_EQ(got->text_embedding.size(), 384u);
  EXPECT_EQ(got->image_embedding.size(), 384u);
  e.event_id = 1;
  e.last_accessed_at = kDay1;
  e.text_embedding = got->text_embedding;
  e.image_embedding = got->image_embedding;
  ExpectSameEvent(*got, e);
  EXPECT_EQ(engine_->agents().Get("alice")->event_count, 1u);
}

TEST_F(EpisodicStoreTest, ClientEmbeddingsAreKeptAsGiven) {
  Event e = MakeEvent(kDay1, 0, 0, "text");
  e.text_embedding.assign(384, 0.0f);
  e.text_embedding[7] = 3.0f;
  Add({e});
  EXPECT_EQ(store().GetEvent("alice", 1)->text_embedding, e.text_embedding);
}

TEST_F(EpisodicStoreTest, IdsIncreaseAndListingFollowsCreationOrderWithTimeRangeAndPages) {
  std::vector<Event> batch;
  for (int i = 0; i < 10; ++i) batch.push_back(MakeEvent(kDay1 + i * kHour, i, 0, "e"));
  EXPECT_EQ(Add(batch), (std::vector<uint64_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(Add({MakeEvent(kDay1, 0, 0, "late")}), std::vector<uint64_t>{11});

  TimeRange range{kDay1 + 2 * kHour, kDay1 + 5 * kHour};  // [2 h, 5 h)
  absl::StatusOr<EpisodicStore::ListPage> page = store().ListEvents("alice", range, 0, 2);
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->events.size(), 2u);
  EXPECT_EQ(page->events[0].event_id, 3u);
  EXPECT_EQ(page->events[1].event_id, 4u);
  ASSERT_TRUE(page->resume_after.has_value());
  page = store().ListEvents("alice", range, *page->resume_after, 2);
  ASSERT_EQ(page->events.size(), 1u);
  EXPECT_EQ(page->events[0].event_id, 5u);
  EXPECT_FALSE(page->resume_after.has_value());

  EXPECT_EQ(store().ListEvents("alice", {kDay1 + kHour, kDay1}, 0, 10).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(EpisodicStoreTest, ABatchWithOneBadEventWritesNothing) {
  std::vector<Event> batch = {MakeEvent(kDay1, 0, 0, "fine"), MakeEvent(kDay1, 0, 0, "bad")};
  batch[1].text_embedding.assign(385, 1.0f);
  ExpectInvalid(batch, "events[1].text_embedding: expected 384 values, got 385");
  EXPECT_TRUE(ListAll().empty());
  EXPECT_EQ(engine_->agents().Get("alice")->event_count, 0u);
  EXPECT_EQ(Add({MakeEvent(kDay1, 0, 0, "first stored")}), std::vector<uint64_t>{1});
}

TEST_F(EpisodicStoreTest, RejectsBadEventsNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Event e = MakeEvent(kDay1, nan, 0, "x");
  ExpectInvalid({e}, "events[0].location");
  e = MakeEvent(kDay1, 0, inf, "x");
  ExpectInvalid({e}, "events[0].location");
  e = MakeEvent(kDay1, 0, 0, "x");
  e.text_embedding.assign(384, 0.1f);
  e.text_embedding[3] = std::numeric_limits<float>::infinity();
  ExpectInvalid({e}, "events[0].text_embedding[3]");
  e.text_embedding.assign(384, 0.0f);
  ExpectInvalid({e}, "events[0].text_embedding: must not be all zeros");
  e = MakeEvent(kDay1, 0, 0, "x");
  e.image = "not an image";
  ExpectInvalid({e}, "events[0].image");
  e.image = MakeSceneImage(400, 400, 0, 0, 255, 0, 0, ".png", 7);  // noisy: > 64 KiB as PNG
  ASSERT_GT(e.image.size(), limits_.max_image_bytes);
  const absl::Status too_big = store().AddEvents("alice", {e}).status();
  EXPECT_EQ(too_big.code(), absl::StatusCode::kResourceExhausted) << too_big;
  EXPECT_NE(too_big.message().find("events[0].image: "), absl::string_view::npos) << too_big;
  e = MakeEvent(kDay1, 0, 0, "x");
  e.event_id = 5;
  ExpectInvalid({e}, "events[0].event_id");
  e = MakeEvent(kDay1, 0, 0, "x");
  e.place = "\xFF\xFE";
  ExpectInvalid({e}, "events[0].place");
  ExpectInvalid({}, "events");
  EXPECT_EQ(store()
                .AddEvents("alice", std::vector<Event>(51, MakeEvent(kDay1, 0, 0, "x")))
                .status()
                .code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(ListAll().empty());
}

TEST_F(EpisodicStoreTest, UnknownAgentIsNotFoundEverywhere) {
  EXPECT_EQ(store().AddEvents("bob", {MakeEvent(kDay1, 0, 0, "x")}).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(store().GetEvent("bob", 1).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store().ListEvents("bob", {}, 0, 1).status().code(), absl::StatusCode::kNotFound);
  const std::vector<uint64_t> ids = {1};
  EXPECT_EQ(store().DeleteEvents("bob", ids).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store().Retrieve("bob", Query(kDay1)).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(EpisodicStoreTest, ExternalModelsRequireClientEmbeddings) {
  CreateAgent("paper", EmbeddingSpec{"text-embedding-3-small", 8, "clip", 4});
  Event e = MakeEvent(kDay1, 0, 0, "needs a vector");
  absl::Status s = store().AddEvents("paper", {e}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("events[0].text_embedding: required"), absl::string_view::npos) << s;
  e.text_embedding = {1, 0, 0, 0, 0, 0, 0, 0};
  e.image = MakeSceneImage(32, 32, 0, 0, 255, 0, 0);
  s = store().AddEvents("paper", {e}).status();
  EXPECT_NE(s.message().find("events[0].image_embedding: required"), absl::string_view::npos) << s;
  e.image_embedding = {0, 1, 0, 0};
  ASSERT_TRUE(store().AddEvents("paper", {e}).ok());

  RetrievalQuery q = Query(kDay1);
  q.text = "free text cannot be embedded here";
  EXPECT_EQ(store().Retrieve("paper", q).status().code(), absl::StatusCode::kInvalidArgument);
  q.text_embedding = {1, 0, 0, 0, 0, 0, 0, 0};
  absl::StatusOr<RetrievalResult> r = store().Retrieve("paper", q);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->results[0].relevance, 1.0, 1e-9);
}

TEST_F(EpisodicStoreTest, DeleteIsAllOrNothingAndAMissingIdIsNotFound) {
  Add({MakeEvent(kDay1, 0, 0, "a"), MakeEvent(kDay1, 0, 0, "b"), MakeEvent(kDay1, 0, 0, "c")});
  const absl::Status missing = store().DeleteEvents("alice", std::vector<uint64_t>{2, 99}).status();
  EXPECT_EQ(missing.code(), absl::StatusCode::kNotFound) << missing;
  EXPECT_NE(missing.message().find("event_ids[1]"), std::string::npos) << missing;
  EXPECT_TRUE(store().GetEvent("alice", 2).ok());  // nothing deleted
  EXPECT_EQ(engine_->agents().Get("alice")->event_count, 3u);

  const std::vector<uint64_t> ids = {2, 2};
  EXPECT_EQ(*store().DeleteEvents("alice", ids), 1u);
  EXPECT_EQ(store().DeleteEvents("alice", ids).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store().GetEvent("alice", 2).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(engine_->agents().Get("alice")->event_count, 2u);
  const std::vector<uint64_t> too_many(51, 1);
  EXPECT_EQ(store().DeleteEvents("alice", too_many).status().code(),
            absl::StatusCode::kResourceExhausted);
  Reopen();
  EXPECT_EQ(ListAll().size(), 2u);
  EXPECT_EQ(engine_->agents().Get("alice")->event_count, 2u);
}

TEST_F(EpisodicStoreTest, RetrieveTouchesLastAccessUnlessReadOnly) {
  Add({MakeEvent(kDay1, 0, 0, "near"), MakeEvent(kDay1, 100, 0, "far")});
  RetrievalQuery q = Query(kDay1 + 3 * kHour, 1);
  q.location = Vec3{0, 0, 0};
  q.read_only = true;
  absl::StatusOr<RetrievalResult> r = store().Retrieve("alice", q);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->results.size(), 1u);
  EXPECT_EQ(r->results[0].event.event_id, 1u);
  EXPECT_EQ(store().GetEvent("alice", 1)->last_accessed_at, kDay1);

  q.read_only = false;
  r = store().Retrieve("alice", q);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->results[0].event.last_accessed_at, kDay1 + 3 * kHour);
  Reopen();  // durable
  EXPECT_EQ(store().GetEvent("alice", 1)->last_accessed_at, kDay1 + 3 * kHour);
  EXPECT_EQ(store().GetEvent("alice", 2)->last_accessed_at, kDay1);
}

TEST_F(EpisodicStoreTest, FiltersSelectTheCandidates) {
  Event a = MakeEvent(kDay1, 0, 0, "coffee with Bob", "Cafe", "conversation");
  a.names = {"Bob"};
  Event b = MakeEvent(kDay1 + kHour, 0, 0, "reading", "Library", "observation");
  Event c = MakeEvent(kDay1 + 2 * kHour, 0, 0, "lunch with Carol", "Cafe", "observation");
  c.names = {"Carol", "Dan"};
  Add({a, b, c});
  const auto ids = [&](RetrievalQuery q) {
    q.read_only = true;
    std::vector<uint64_t> out;
    absl::StatusOr<RetrievalResult> r = store().Retrieve("alice", q);
    EXPECT_TRUE(r.ok()) << r.status();
    if (r.ok()) {
      for (const ScoredEvent& s : r->results) out.push_back(s.event.event_id);
      EXPECT_EQ(r->candidates, out.size());
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  RetrievalQuery q = Query(kDay1 + 3 * kHour);
  EXPECT_EQ(ids(q), (std::vector<uint64_t>{1, 2, 3}));
  q.filter.places = {"Cafe"};
  EXPECT_EQ(ids(q), (std::vector<uint64_t>{1, 3}));
  q.filter.kinds = {"observation"};
  EXPECT_EQ(ids(q), (std::vector<uint64_t>{3}));
  q.filter = {};
  q.filter.names = {"Dan", "Bob"};
  EXPECT_EQ(ids(q), (std::vector<uint64_t>{1, 3}));
  q.filter = {};
  q.filter.created = TimeRange{kDay1 + kHour, kDay1 + 2 * kHour};
  EXPECT_EQ(ids(q), (std::vector<uint64_t>{2}));
  q.filter.created = TimeRange{kDay1 + 2 * kHour, kDay1};
  const absl::Status s = store().Retrieve("alice", q).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("filter.created_after"), absl::string_view::npos) << s;
  q.filter.created = TimeRange{kDay1 + 5 * kHour, std::nullopt};
  EXPECT_TRUE(ids(q).empty());
}

TEST_F(EpisodicStoreTest, RejectsBadQueriesNamingTheField) {
  Add({MakeEvent(kDay1, 0, 0, "x")});
  const auto expect = [&](RetrievalQuery q, const std::string& field) {
    const absl::Status s = store().Retrieve("alice", q).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(s.message().find(field), absl::string_view::npos) << s;
  };
  expect(Query(kDay1, 0), "top_k");
  EXPECT_EQ(store().Retrieve("alice", Query(kDay1, 21)).status().code(),
            absl::StatusCode::kResourceExhausted);
  RetrievalQuery q = Query(kDay1);
  q.location = Vec3{std::nan(""), 0, 0};
  expect(q, "location");
  q = Query(kDay1);
  q.text_embedding = {1, 2, 3};
  expect(q, "text_embedding: expected 384 values, got 3");
  q = Query(kDay1);
  q.image = "garbage";
  expect(q, "image");
  q = Query(kDay1);
  q.params.epsilon_m = -1;
  expect(q, "epsilon_m");
  q = Query(kDay1);
  q.params.recency_weight = std::numeric_limits<double>::infinity();
  expect(q, "weights.recency");
  q = Query(kDay1);
  q.params.recency_weight = 0;
  expect(q, "weights");
}

TEST_F(EpisodicStoreTest, RetrieveEqualsTheScorerOverTheStoredEvents) {
  std::vector<Event> batch;
  const char* texts[] = {"party at the park", "bought bread", "Bob likes jazz", "party planning"};
  for (int i = 0; i < 40; ++i) {
    Event e = MakeEvent(kDay1 + i * 60000000LL, (i * 37) % 50, (i * 11) % 30, texts[i % 4]);
    if (i % 5 == 0) e.location.reset();
    if (i % 3 == 0)
      e.image = MakeSceneImage(32, 32, 0, static_cast<uint8_t>(i * 6), 200, i % 20, 5);
    batch.push_back(e);
  }
  Add(batch);
  RetrievalQuery q = Query(kDay1 + 2 * kHour, 7);
  q.location = Vec3{10, 10, 0};
  q.text = "party";
  q.image = MakeSceneImage(32, 32, 0, 60, 200, 4, 5);
  q.read_only = true;
  absl::StatusOr<RetrievalResult> r = store().Retrieve("alice", q);
  ASSERT_TRUE(r.ok()) << r.status();

  const std::vector<Event> all = ListAll();
  std::vector<ScoringCandidate> candidates;
  for (const Event& e : all) {
    candidates.push_back(
        {e.event_id, e.last_accessed_at, e.location, e.text_embedding, e.image_embedding});
  }
  const std::vector<float> qt = HashedTextEmbedder(384).Embed(q.text);
  const std::vector<float> qi = *perception::DescribeImage(q.image, 1 << 20);
  ScoringQuery sq{q.time, q.location, qt, qi, q.top_k, q.params};
  const absl::StatusOr<Ranking> expected = ScoreReference(sq, candidates);
  ASSERT_TRUE(expected.ok());
  ASSERT_EQ(r->results.size(), expected->top.size());
  EXPECT_EQ(r->candidates, all.size());
  for (size_t i = 0; i < r->results.size(); ++i) {
    EXPECT_EQ(r->results[i].event.event_id, expected->top[i].scored.event.event_id) << i;
    EXPECT_EQ(r->results[i].score, expected->top[i].scored.score) << i;
  }
}

TEST_F(EpisodicStoreTest, EverythingSurvivesReopen) {
  std::vector<Event> batch;
  for (int i = 0; i < 25; ++i) {
    Event e =
        MakeEvent(kDay1 + i, i, -i, "event " + std::to_string(i), "P" + std::to_string(i % 3));
    e.names = {"n" + std::to_string(i)};
    if (i % 4 == 0) e.image = MakeSceneImage(16, 16, 0, 0, static_cast<uint8_t>(i * 9), 0, 0);
    batch.push_back(e);
  }
  Add(batch);
  RetrievalQuery q = Query(kDay1 + kHour, 5);
  q.text = "event 3";
  ASSERT_TRUE(store().Retrieve("alice", q).ok());  // touches 5 events
  const std::vector<Event> before = ListAll();
  const AgentInfo agent_before = *engine_->agents().Get("alice");
  Reopen();
  const std::vector<Event> after = ListAll();
  ASSERT_EQ(before.size(), after.size());
  for (size_t i = 0; i < before.size(); ++i) ExpectSameEvent(before[i], after[i]);
  const AgentInfo agent_after = *engine_->agents().Get("alice");
  EXPECT_EQ(agent_after.event_count, agent_before.event_count);
  EXPECT_EQ(Add({MakeEvent(kDay1, 0, 0, "next")}), std::vector<uint64_t>{26});
}

}  // namespace
}  // namespace ella::engine

namespace ella::engine {
namespace {

TEST_F(EpisodicStoreTest, EventQuotaRefusesWholeBatchesUntilEventsAreDeleted) {
  limits_.max_events_per_agent = 5;
  Reopen();
  Add({MakeEvent(kDay1, 0, 0, "a"), MakeEvent(kDay1, 0, 0, "b"), MakeEvent(kDay1, 0, 0, "c")});
  const absl::Status over =
      store()
          .AddEvents("alice", {MakeEvent(kDay1, 0, 0, "d"), MakeEvent(kDay1, 0, 0, "e"),
                               MakeEvent(kDay1, 0, 0, "f")})
          .status();
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted) << over;
  EXPECT_NE(over.message().find("quota of 5"), absl::string_view::npos) << over;
  EXPECT_EQ(ListAll().size(), 3u);  // nothing of the refused batch
  Add({MakeEvent(kDay1, 0, 0, "d"), MakeEvent(kDay1, 0, 0, "e")});
  EXPECT_EQ(store().AddEvents("alice", {MakeEvent(kDay1, 0, 0, "f")}).status().code(),
            absl::StatusCode::kResourceExhausted);
  ASSERT_EQ(*store().DeleteEvents("alice", std::vector<uint64_t>{1}), 1u);
  Add({MakeEvent(kDay1, 0, 0, "f")});
  EXPECT_EQ(ListAll().size(), 5u);
}

TEST_F(EpisodicStoreTest, ByteQuotaCountsWhatIsStoredAcrossRestartsAndDeletes) {
  Add({MakeEvent(kDay1, 0, 0, "measure")});
  ASSERT_EQ(*store().DeleteEvents("alice", std::vector<uint64_t>{1}), 1u);
  // One event with a 384-d text vector costs ~1.6 KB: a quota for about three of them.
  limits_.max_bytes_per_agent = 5000;
  Reopen();
  size_t added = 0;
  absl::Status status;
  while ((status = store().AddEvents("alice", {MakeEvent(kDay1, 0, 0, "x")}).status()).ok()) {
    ++added;
    ASSERT_LT(added, 100u);
  }
  EXPECT_EQ(status.code(), absl::StatusCode::kResourceExhausted) << status;
  EXPECT_NE(status.message().find("--max-bytes-per-agent"), absl::string_view::npos) << status;
  EXPECT_GE(added, 2u);
  Reopen();  // the stored bytes are recounted from RocksDB
  EXPECT_EQ(store().AddEvents("alice", {MakeEvent(kDay1, 0, 0, "x")}).status().code(),
            absl::StatusCode::kResourceExhausted);
  const std::vector<Event> all = ListAll();
  ASSERT_EQ(*store().DeleteEvents("alice", std::vector<uint64_t>{all.front().event_id}), 1u);
  EXPECT_TRUE(store().AddEvents("alice", {MakeEvent(kDay1, 0, 0, "x")}).ok());
}

}  // namespace
}  // namespace ella::engine
