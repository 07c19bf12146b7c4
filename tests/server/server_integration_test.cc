// ella-memory-server end to end over gRPC on loopback: the client library against the real
// server over real RocksDB, including restarts and every bad input of the v1 contract.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "server_fixture.h"
#include "test_images.h"

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::MakeSceneImage;
using ::ella::testing::ServerTest;

using ::ella::testing::kDay1Seconds;
const char* const kTexts[] = {
    "Bob talked about the party at the park", "bought bread and milk at the grocery store",
    "Carol is organising a picnic on Saturday", "the library was quiet, read about gardening",
    "saw Dan jogging near the river"};
const char* const kPlaces[] = {"Cafe Lumiere", "Grocery", "Park", "Library", "Riverside"};

v1::Event MakeEvent(int i) {
  v1::Event e;
  e.mutable_created_at()->set_seconds(kDay1Seconds + i * 5);
  e.mutable_location()->set_x((i * 37) % 600);
  e.mutable_location()->set_y((i * 91) % 600);
  e.set_place(kPlaces[i % 5]);
  e.set_description(std::string(kTexts[i % 5]) + " #" + std::to_string(i));
  e.set_kind(i % 7 == 0 ? "conversation" : "observation");
  e.add_names(i % 2 == 0 ? "Bob" : "Carol");
  return e;
}

v1::RetrieveRequest PartyQuery(const std::string& agent) {
  v1::RetrieveRequest q;
  q.set_agent_id(agent);
  q.mutable_time()->set_seconds(kDay1Seconds + 3 * 3600);
  q.mutable_location()->set_x(100);
  q.mutable_location()->set_y(200);
  q.set_text("where is the party");
  q.set_top_k(10);
  q.set_read_only(true);
  return q;
}

class ServerIntegrationTest : public ServerTest {
 protected:
  void CreateAgent(const std::string& id) {
    v1::CreateAgentRequest request;
    request.set_agent_id(id);
    request.set_display_name("Agent " + id);
    absl::StatusOr<v1::Agent> agent = client_->CreateAgent(request);
    ASSERT_TRUE(agent.ok()) << agent.status();
  }

  void AddEvents(const std::string& agent, int count) {
    constexpr int kBatch = 250;
    for (int start = 0; start < count; start += kBatch) {
      std::vector<v1::Event> batch;
      for (int i = start; i < std::min(count, start + kBatch); ++i) batch.push_back(MakeEvent(i));
      absl::StatusOr<std::vector<uint64_t>> ids = client_->AddEvents(agent, batch);
      ASSERT_TRUE(ids.ok()) << ids.status();
      ASSERT_EQ(ids->size(), batch.size());
      EXPECT_EQ(ids->front(), static_cast<uint64_t>(start + 1));
    }
  }

  static std::vector<std::pair<uint64_t, double>> Ranking(const v1::RetrieveResponse& r) {
    std::vector<std::pair<uint64_t, double>> out;
    for (const v1::ScoredEvent& s : r.results()) out.emplace_back(s.event().event_id(), s.score());
    return out;
  }
};

TEST_F(ServerIntegrationTest, ThousandEventsRetrieveTheSameAfterARestart) {
  CreateAgent("alice");
  AddEvents("alice", 1000);
  absl::StatusOr<v1::Agent> agent = client_->GetAgent("alice");
  ASSERT_TRUE(agent.ok());
  EXPECT_EQ(agent->event_count(), 1000u);

  absl::StatusOr<v1::RetrieveResponse> before = client_->Retrieve(PartyQuery("alice"));
  ASSERT_TRUE(before.ok()) << before.status();
  ASSERT_EQ(before->results_size(), 10);
  EXPECT_EQ(before->stats().candidates(), 1000u);
  EXPECT_TRUE(before->stats().proximity_used());
  EXPECT_TRUE(before->stats().relevance_used());
  for (int i = 1; i < before->results_size(); ++i) {
    EXPECT_GE(before->results(i - 1).score(), before->results(i).score());
  }
  // The party events should win on relevance: most of the top ten mention it.
  int party = 0;
  for (const v1::ScoredEvent& s : before->results()) {
    party += s.event().description().find("party") != std::string::npos;
  }
  EXPECT_GE(party, 5);

  Restart();
  absl::StatusOr<v1::RetrieveResponse> after = client_->Retrieve(PartyQuery("alice"));
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(Ranking(*before), Ranking(*after));
  EXPECT_EQ(client_->GetAgent("alice")->event_count(), 1000u);
}

TEST_F(ServerIntegrationTest, AnAgentReportsTheBytesOfEachMemoryThroughRestarts) {
  CreateAgent("alice");
  absl::StatusOr<v1::Agent> empty = client_->GetAgent("alice");
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(empty->episodic_bytes() + empty->semantic_bytes() + empty->spatial_bytes(), 0u);

  AddEvents("alice", 10);
  v1::AddKnowledgeRequest knowledge;
  knowledge.set_agent_id("alice");
  knowledge.set_create_missing_nodes(true);
  v1::KnowledgeItem* item = knowledge.add_items();
  item->set_subject("Bob");
  item->set_predicate("likes");
  item->set_object("Old Cafe");
  item->mutable_valid_from()->set_seconds(1746090000);
  ASSERT_TRUE(client_->AddKnowledge(knowledge).ok());
  v1::IntegrateVoxelsRequest voxels;
  voxels.set_agent_id("alice");
  voxels.set_voxel_size_m(0.1);
  v1::VoxelBlock* block = voxels.add_blocks();
  block->add_indices(0);
  block->add_hits(1);
  ASSERT_TRUE(client_->IntegrateVoxels(voxels).ok());

  absl::StatusOr<v1::Agent> full = client_->GetAgent("alice");
  ASSERT_TRUE(full.ok()) << full.status();
  EXPECT_GT(full->episodic_bytes(), 0u);
  EXPECT_GT(full->semantic_bytes(), 0u);
  EXPECT_GT(full->spatial_bytes(), 0u);
  // Recomputed from RocksDB at start-up: the same after a restart.
  Restart();
  absl::StatusOr<std::vector<v1::Agent>> listed = client_->ListAgents();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].episodic_bytes(), full->episodic_bytes());
  EXPECT_EQ((*listed)[0].semantic_bytes(), full->semantic_bytes());
  EXPECT_EQ((*listed)[0].spatial_bytes(), full->spatial_bytes());

  ASSERT_TRUE(client_->DeleteEvents("alice", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}).ok());
  EXPECT_EQ(client_->GetAgent("alice")->episodic_bytes(), 0u);
}

TEST_F(ServerIntegrationTest, AnAgentMovesToAnotherServerThroughItsArchive) {
  CreateAgent("alice");
  AddEvents("alice", 3000);  // with images below: several 1 MiB messages each way
  std::vector<v1::Event> pictured;
  for (int i = 0; i < 4; ++i) {
    v1::Event e = MakeEvent(5000 + i);
    e.set_image(MakeSceneImage(320, 240, 30, 60, 200, 40 + 20 * i, 100, ".png", 7 + i));
    pictured.push_back(e);
  }
  ASSERT_TRUE(client_->AddEvents("alice", pictured).ok());
  std::string archive;
  size_t messages = 0;
  ASSERT_TRUE(client_
                  ->ExportAgent("alice",
                                [&](const std::string& chunk) {
                                  archive += chunk;
                                  ++messages;
                                  return absl::OkStatus();
                                })
                  .ok());
  EXPECT_GT(messages, 1u);

  ServerConfig other_config;
  other_config.listen = "127.0.0.1:0";
  other_config.engine.data_dir = dir_.Sub("other");
  absl::StatusOr<std::unique_ptr<MemoryServer>> other = MemoryServer::Start(other_config);
  ASSERT_TRUE(other.ok()) << other.status();
  client::ClientConfig other_client_config;
  other_client_config.target = (*other)->address();
  client::MemoryClient other_client(other_client_config);
  const auto send = [&](bool replace, size_t piece) {
    size_t at = 0;
    return other_client.ImportAgent(replace, [&](std::string& chunk) -> absl::StatusOr<bool> {
      if (at >= archive.size()) return false;
      chunk = archive.substr(at, piece);
      at += piece;
      return true;
    });
  };
  absl::StatusOr<v1::ImportAgentResponse> imported = send(false, 300000);
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->agent().event_count(), 3004u);
  EXPECT_EQ(imported->bytes(), archive.size());
  EXPECT_EQ(send(false, 1 << 20).status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_TRUE(send(true, 1 << 20).ok());

  const absl::StatusOr<v1::RetrieveResponse> here = client_->Retrieve(PartyQuery("alice"));
  const absl::StatusOr<v1::RetrieveResponse> there = other_client.Retrieve(PartyQuery("alice"));
  ASSERT_TRUE(here.ok() && there.ok());
  EXPECT_EQ(Ranking(*there), Ranking(*here));
  const absl::StatusOr<v1::Event> image = other_client.GetEvent("alice", 3004);
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_EQ(image->image(), pictured[3].image());

  // A truncated upload creates nothing, and an export of a missing agent is NOT_FOUND.
  archive.resize(archive.size() / 2);
  ASSERT_TRUE(other_client.DeleteAgent("alice").ok());
  EXPECT_EQ(send(false, 1 << 20).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(other_client.GetAgent("alice").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(
      client_->ExportAgent("ghost", [](const std::string&) { return absl::OkStatus(); }).code(),
      absl::StatusCode::kNotFound);
}

TEST_F(ServerIntegrationTest, RetrievalTouchesAreDurableAcrossRestart) {
  CreateAgent("alice");
  AddEvents("alice", 20);
  v1::RetrieveRequest q = PartyQuery("alice");
  q.set_read_only(false);
  q.set_top_k(3);
  absl::StatusOr<v1::RetrieveResponse> r = client_->Retrieve(q);
  ASSERT_TRUE(r.ok());
  const uint64_t touched = r->results(0).event().event_id();
  EXPECT_EQ(r->results(0).event().last_accessed_at().seconds(), q.time().seconds());
  Restart();
  absl::StatusOr<v1::Event> e = client_->GetEvent("alice", touched);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->last_accessed_at().seconds(), q.time().seconds());
}

TEST_F(ServerIntegrationTest, ListEventsStreamsInCreationOrder) {
  CreateAgent("alice");
  AddEvents("alice", 600);  // more than one server page
  v1::ListEventsRequest request;
  request.set_agent_id("alice");
  absl::StatusOr<std::vector<v1::Event>> all = client_->ListEvents(request);
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->size(), 600u);
  for (size_t i = 0; i < all->size(); ++i) EXPECT_EQ((*all)[i].event_id(), i + 1);
  EXPECT_EQ((*all)[0].text_embedding_size(), 384);

  request.set_limit(300);
  request.mutable_created_after()->set_seconds(kDay1Seconds + 100 * 5);
  absl::StatusOr<std::vector<v1::Event>> some = client_->ListEvents(request);
  ASSERT_TRUE(some.ok());
  ASSERT_EQ(some->size(), 300u);
  EXPECT_EQ(some->front().event_id(), 101u);
  EXPECT_EQ(some->back().event_id(), 400u);

  int seen = 0;  // the caller may stop early
  EXPECT_TRUE(client_->ListEvents(request, [&](const v1::Event&) { return ++seen < 5; }).ok());
  EXPECT_EQ(seen, 5);
}

TEST_F(ServerIntegrationTest, ConcurrentWritersGetDistinctIds) {
  CreateAgent("alice");
  constexpr int kThreads = 4, kBatches = 10, kPerBatch = 20;
  std::vector<std::vector<uint64_t>> ids(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int b = 0; b < kBatches; ++b) {
        std::vector<v1::Event> batch;
        for (int i = 0; i < kPerBatch; ++i) batch.push_back(MakeEvent(i));
        absl::StatusOr<std::vector<uint64_t>> got = client_->AddEvents("alice", batch);
        if (got.ok()) ids[t].insert(ids[t].end(), got->begin(), got->end());
      }
    });
  }
  for (std::thread& t : threads) t.join();
  std::set<uint64_t> unique;
  for (const auto& v : ids) unique.insert(v.begin(), v.end());
  EXPECT_EQ(unique.size(), static_cast<size_t>(kThreads * kBatches * kPerBatch));
  EXPECT_EQ(*unique.rbegin(), unique.size());
  EXPECT_EQ(client_->GetAgent("alice")->event_count(), unique.size());
}

TEST_F(ServerIntegrationTest, EveryBadInputGetsItsStatusAndWritesNothing) {
  CreateAgent("alice");
  AddEvents("alice", 3);
  const std::string image = MakeSceneImage(32, 32, 0, 0, 255, 0, 0);
  const auto with_event = [](const std::function<void(v1::Event&)>& edit) {
    v1::Event e = MakeEvent(1);
    edit(e);
    return std::vector<v1::Event>{e};
  };
  const auto add = [&](std::vector<v1::Event> events) {
    return client_->AddEvents("alice", std::move(events)).status();
  };
  const auto retrieve = [&](const std::function<void(v1::RetrieveRequest&)>& edit) {
    v1::RetrieveRequest q = PartyQuery("alice");
    edit(q);
    return client_->Retrieve(q).status();
  };
  const auto create = [&](const std::string& id) {
    v1::CreateAgentRequest request;
    request.set_agent_id(id);
    return client_->CreateAgent(request).status();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();

  struct Case {
    std::string name;
    std::function<absl::Status()> call;
    absl::StatusCode code;
    std::string field;  // must appear in the message
  };
  const std::vector<Case> cases = {
      {"empty agent_id", [&] { return create(""); }, absl::StatusCode::kInvalidArgument,
       "agent_id"},
      {"over-long agent_id", [&] { return create(std::string(129, 'x')); },
       absl::StatusCode::kInvalidArgument, "agent_id"},
      {"duplicate agent", [&] { return create("alice"); }, absl::StatusCode::kAlreadyExists,
       "alice"},
      {"unknown agent get", [&] { return client_->GetAgent("nobody").status(); },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown agent add", [&] { return client_->AddEvents("nobody", {MakeEvent(1)}).status(); },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown agent retrieve", [&] { return client_->Retrieve(PartyQuery("nobody")).status(); },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown agent list",
       [&] {
         v1::ListEventsRequest r;
         r.set_agent_id("nobody");
         return client_->ListEvents(r).status();
       },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown agent delete", [&] { return client_->DeleteAgent("nobody"); },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown event", [&] { return client_->GetEvent("alice", 999).status(); },
       absl::StatusCode::kNotFound, "999"},
      {"wrong embedding size",
       [&] {
         return add(with_event([](v1::Event& e) {
           for (int i = 0; i < 383; ++i) e.add_text_embedding(0.5f);
         }));
       },
       absl::StatusCode::kInvalidArgument,
       "events[0].text_embedding: expected 384 values, got 383"},
      {"NaN coordinate",
       [&] { return add(with_event([&](v1::Event& e) { e.mutable_location()->set_y(nan); })); },
       absl::StatusCode::kInvalidArgument, "events[0].location"},
      {"infinite embedding value",
       [&] {
         return add(with_event([&](v1::Event& e) {
           for (int i = 0; i < 384; ++i) e.add_image_embedding(i == 9 ? inf : 0.1f);
         }));
       },
       absl::StatusCode::kInvalidArgument, "events[0].image_embedding[9]"},
      {"NaN query location",
       [&] { return retrieve([&](v1::RetrieveRequest& q) { q.mutable_location()->set_z(nan); }); },
       absl::StatusCode::kInvalidArgument, "location"},
      {"infinite query embedding",
       [&] {
         return retrieve([&](v1::RetrieveRequest& q) {
           for (int i = 0; i < 384; ++i) q.add_text_embedding(i == 0 ? -inf : 1.0f);
         });
       },
       absl::StatusCode::kInvalidArgument, "text_embedding[0]"},
      {"top_k 0", [&] { return retrieve([](v1::RetrieveRequest& q) { q.set_top_k(0); }); },
       absl::StatusCode::kInvalidArgument, "top_k"},
      {"top_k above limit",
       [&] { return retrieve([](v1::RetrieveRequest& q) { q.set_top_k(1001); }); },
       absl::StatusCode::kResourceExhausted, "top_k: 1001 exceeds the limit of 1000"},
      {"batch above limit", [&] { return add(std::vector<v1::Event>(1001, MakeEvent(1))); },
       absl::StatusCode::kResourceExhausted, "events: 1001 events exceeds the batch limit"},
      {"image above limit",
       [&] {
         return add(with_event([](v1::Event& e) { e.set_image(std::string(9u << 20, 'x')); }));
       },
       absl::StatusCode::kResourceExhausted, "events[0].image"},
      {"image not decodable",
       [&] { return add(with_event([](v1::Event& e) { e.set_image("\x89PNG garbage"); })); },
       absl::StatusCode::kInvalidArgument, "events[0].image"},
      {"query image not decodable",
       [&] { return retrieve([](v1::RetrieveRequest& q) { q.set_image("nope"); }); },
       absl::StatusCode::kInvalidArgument, "image"},
      {"missing query time",
       [&] { return retrieve([](v1::RetrieveRequest& q) { q.clear_time(); }); },
       absl::StatusCode::kInvalidArgument, "time: required"},
      {"missing event time",
       [&] { return add(with_event([](v1::Event& e) { e.clear_created_at(); })); },
       absl::StatusCode::kInvalidArgument, "events[0].created_at"},
      {"inverted retrieve time range",
       [&] {
         return retrieve([](v1::RetrieveRequest& q) {
           q.mutable_filter()->mutable_created_after()->set_seconds(200);
           q.mutable_filter()->mutable_created_before()->set_seconds(100);
         });
       },
       absl::StatusCode::kInvalidArgument, "filter.created_after"},
      {"inverted list time range",
       [&] {
         v1::ListEventsRequest r;
         r.set_agent_id("alice");
         r.mutable_created_after()->set_seconds(200);
         r.mutable_created_before()->set_seconds(100);
         return client_->ListEvents(r).status();
       },
       absl::StatusCode::kInvalidArgument, "created_after"},
      {"negative weight",
       [&] {
         return retrieve([](v1::RetrieveRequest& q) { q.mutable_weights()->set_recency(-1); });
       },
       absl::StatusCode::kInvalidArgument, "weights.recency"},
  };
  for (const Case& c : cases) {
    const absl::Status s = c.call();
    EXPECT_EQ(s.code(), c.code) << c.name << ": " << s;
    EXPECT_NE(s.message().find(c.field), absl::string_view::npos) << c.name << ": " << s;
  }
  // Still serving, and nothing was written by any of them.
  absl::StatusOr<std::vector<v1::Agent>> agents = client_->ListAgents();
  ASSERT_TRUE(agents.ok()) << agents.status();
  ASSERT_EQ(agents->size(), 1u);
  EXPECT_EQ((*agents)[0].event_count(), 3u);
  v1::ListEventsRequest list;
  list.set_agent_id("alice");
  EXPECT_EQ(client_->ListEvents(list)->size(), 3u);
  EXPECT_EQ(client_->AddEvents("alice", {MakeEvent(9)})->front(), 4u);
}

class SmallMessageServerTest : public ServerTest {
 protected:
  void SetUp() override {
    config_.max_message_bytes = 256 << 10;
    ServerTest::SetUp();
  }
};

TEST_F(SmallMessageServerTest, MessagesAboveTheLimitAreRefused) {
  v1::CreateAgentRequest request;
  request.set_agent_id("alice");
  ASSERT_TRUE(client_->CreateAgent(request).ok());
  v1::Event e = MakeEvent(1);
  e.set_description(std::string(60 << 10, 'a'));
  const absl::Status s = client_->AddEvents("alice", std::vector<v1::Event>(5, e)).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_EQ(client_->GetAgent("alice")->event_count(), 0u);
}

TEST(MemoryServerStartTest, ASecondServerOnTheSameDataDirectoryIsRefused) {
  ella::testing::TempDir dir;
  ServerConfig config;
  config.listen = "127.0.0.1:0";
  config.engine.data_dir = dir.Sub("data");
  absl::StatusOr<std::unique_ptr<MemoryServer>> first = MemoryServer::Start(config);
  ASSERT_TRUE(first.ok()) << first.status();
  const absl::Status second = MemoryServer::Start(config).status();
  EXPECT_EQ(second.code(), absl::StatusCode::kFailedPrecondition) << second;
}

TEST_F(ServerIntegrationTest, ShutdownDoesNotWaitForIdleClientConnections) {
  ASSERT_TRUE(client_->ListAgents().ok());  // the client stays connected, with nothing running
  // Were idle connections waited for, this would wait for the hour of grace (and time out).
  server_->Shutdown(std::chrono::hours(1));
  EXPECT_EQ(client_->ListAgents().status().code(), absl::StatusCode::kUnavailable);
}

TEST(MemoryServerStartTest, ASecondServerOnATakenPortFailsToStart) {
  ella::testing::TempDir dir;
  ServerConfig config;
  config.listen = "127.0.0.1:0";
  config.engine.data_dir = dir.Sub("first");
  absl::StatusOr<std::unique_ptr<MemoryServer>> first = MemoryServer::Start(config);
  ASSERT_TRUE(first.ok()) << first.status();
  // Another data directory, the first server's port: with SO_REUSEPORT both would listen and
  // split the calls between two databases.
  config.listen = (*first)->address();
  config.engine.data_dir = dir.Sub("second");
  const absl::Status second = MemoryServer::Start(config).status();
  EXPECT_EQ(second.code(), absl::StatusCode::kUnavailable) << second;
  EXPECT_NE(second.message().find((*first)->address()), std::string::npos) << second;
}

}  // namespace
}  // namespace ella::server
