// SemanticMemory over gRPC on loopback: the community case end to end, persistence across a
// server restart, Context, and every bad input with its status and field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server_fixture.h"

namespace ella::server {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::testing::ServerTest;

using ::ella::testing::kDay1Seconds;

v1::KnowledgeItem Item(const std::string& subject, const std::string& predicate,
                       const std::string& object, int64_t hours = 0) {
  v1::KnowledgeItem i;
  i.set_subject(subject);
  i.set_predicate(predicate);
  i.set_object(object);
  i.mutable_valid_from()->set_seconds(kDay1Seconds + hours * 3600);
  return i;
}

class SemanticMemoryTest : public ServerTest {
 protected:
  void SetUp() override {
    config_.engine.limits.max_knowledge_per_batch = 50;
    ServerTest::SetUp();
    v1::CreateAgentRequest request;
    request.set_agent_id("alice");
    ASSERT_TRUE(client_->CreateAgent(request).ok());
  }

  void Seed() {
    v1::ImportSeedKnowledgeRequest seed;
    seed.set_agent_id("alice");
    seed.mutable_time()->set_seconds(kDay1Seconds);
    seed.set_json(R"({"name": "Alice", "living_place": "Elm Flat",
      "familiar_agents": [{"name": "Bob"}, {"name": "Carol"}],
      "groups": [{"name": "Red Team", "place": "Old Cafe", "members": ["Bob", "Dan"]},
                 {"name": "Blue Team", "place": "Library", "members": ["Carol"]}]})");
    absl::StatusOr<v1::ImportSeedKnowledgeResponse> imported = client_->ImportSeedKnowledge(seed);
    ASSERT_TRUE(imported.ok()) << imported.status();
    EXPECT_EQ(imported->items(), 8u);
  }

  v1::MultiHopRequest MeetingQuestion() {
    v1::MultiHopRequest q;
    q.set_agent_id("alice");
    q.set_text("Where does Bob's group meet?");
    q.set_top_k(3);
    q.mutable_filter()->mutable_valid_at()->set_seconds(kDay1Seconds + 3600);
    return q;
  }
};

TEST_F(SemanticMemoryTest, MultiHopAndContextOverTheWireSurviveARestart) {
  Seed();
  absl::StatusOr<v1::MultiHopResponse> before = client_->MultiHop(MeetingQuestion());
  ASSERT_TRUE(before.ok()) << before.status();
  ASSERT_GT(before->results_size(), 0);
  EXPECT_EQ(before->results(0).item().object(), "Old Cafe");
  EXPECT_EQ(before->results(0).item().predicate(), "meets_at");

  std::vector<v1::Event> events(2);
  events[0].mutable_created_at()->set_seconds(kDay1Seconds + 600);
  events[0].set_description("Bob invited me to the Red Team meeting.");
  events[0].add_names("Bob");
  events[1].mutable_created_at()->set_seconds(kDay1Seconds + 1200);
  events[1].set_description("Bought flowers.");
  ASSERT_TRUE(client_->AddEvents("alice", events).ok());

  Restart();
  absl::StatusOr<v1::MultiHopResponse> after = client_->MultiHop(MeetingQuestion());
  ASSERT_TRUE(after.ok()) << after.status();
  ASSERT_EQ(after->results_size(), before->results_size());
  for (int i = 0; i < after->results_size(); ++i) {
    EXPECT_EQ(after->results(i).item().item_id(), before->results(i).item().item_id());
  }

  v1::GetNodeRequest get;
  get.set_agent_id("alice");
  get.set_name("bob");
  get.set_include_items(true);
  get.set_max_event_ids(10);
  absl::StatusOr<v1::GetNodeResponse> bob = client_->GetNode(get);
  ASSERT_TRUE(bob.ok()) << bob.status();
  EXPECT_EQ(bob->node().name(), "Bob");
  EXPECT_EQ(bob->items_size(), 2);  // Alice knows Bob; Bob is a member of Red Team
  ASSERT_EQ(bob->event_ids_size(), 1);

  v1::ContextRequest context;
  context.set_agent_id("alice");
  context.mutable_time()->set_seconds(kDay1Seconds + 3600);
  context.set_text("Where does Bob's group meet?");
  context.set_top_events(2);
  context.set_top_items(2);
  context.set_read_only(true);
  absl::StatusOr<v1::ContextResponse> merged = client_->Context(context);
  ASSERT_TRUE(merged.ok()) << merged.status();
  ASSERT_EQ(merged->events_size(), 2);
  // The events are the episodic retrieval's own answer for the same query.
  v1::RetrieveRequest retrieve;
  retrieve.set_agent_id("alice");
  *retrieve.mutable_time() = context.time();
  retrieve.set_text(context.text());
  retrieve.set_top_k(2);
  retrieve.set_read_only(true);
  absl::StatusOr<v1::RetrieveResponse> alone = client_->Retrieve(retrieve);
  ASSERT_TRUE(alone.ok());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(merged->events(i).event().event_id(), alone->results(i).event().event_id());
    EXPECT_EQ(merged->events(i).score(), alone->results(i).score());
  }
  ASSERT_EQ(merged->items_size(), 2);
  EXPECT_EQ(merged->items(0).item().object(), "Old Cafe");
  ASSERT_EQ(merged->seeds_size(), 1);
  EXPECT_EQ(merged->seeds(0), "bob");
}

TEST_F(SemanticMemoryTest, EveryBadInputGetsItsStatusAndWritesNothing) {
  Seed();
  const auto count_items = [&] {
    v1::QueryKnowledgeRequest q;
    q.set_agent_id("alice");
    q.set_text("anything");
    q.set_top_k(1);
    q.mutable_filter()->set_any_validity(true);
    absl::StatusOr<v1::QueryKnowledgeResponse> r = client_->QueryKnowledge(q);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? r->candidates() : 0;
  };
  const uint64_t items_before = count_items();
  const auto add = [&](std::vector<v1::KnowledgeItem> items, bool create = false) {
    v1::AddKnowledgeRequest r;
    r.set_agent_id("alice");
    r.set_create_missing_nodes(create);
    for (auto& i : items) *r.add_items() = i;
    return client_->AddKnowledge(r).status();
  };
  const auto edited = [](std::function<void(v1::KnowledgeItem&)> edit) {
    v1::KnowledgeItem i = Item("Bob", "likes", "Carol");
    edit(i);
    return std::vector<v1::KnowledgeItem>{Item("Bob", "likes", "Dan"), i};
  };
  const auto nodes = [&](std::function<void(v1::Node&)> edit) {
    v1::UpsertNodesRequest r;
    r.set_agent_id("alice");
    r.add_nodes()->set_name("Fine Place");
    edit(*r.add_nodes());
    return client_->UpsertNodes(r).status();
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();

  struct Case {
    std::string name;
    std::function<absl::Status()> call;
    absl::StatusCode code;
    std::string field;
  };
  const std::vector<Case> cases = {
      {"unknown agent",
       [&] {
         v1::AddKnowledgeRequest r;
         r.set_agent_id("nobody");
         *r.add_items() = Item("Bob", "likes", "Dan");
         return client_->AddKnowledge(r).status();
       },
       absl::StatusCode::kNotFound, "nobody"},
      {"unknown object node", [&] { return add(edited([](auto& i) { i.set_object("Zed"); })); },
       absl::StatusCode::kNotFound, "items[1].object"},
      {"empty subject", [&] { return add(edited([](auto& i) { i.set_subject(""); })); },
       absl::StatusCode::kInvalidArgument, "items[1].subject"},
      {"punctuation-only name", [&] { return add(edited([](auto& i) { i.set_subject("--"); })); },
       absl::StatusCode::kInvalidArgument, "items[1].subject"},
      {"empty predicate", [&] { return add(edited([](auto& i) { i.set_predicate(""); })); },
       absl::StatusCode::kInvalidArgument, "items[1].predicate"},
      {"object and literal",
       [&] { return add(edited([](auto& i) { i.set_object_literal("x"); })); },
       absl::StatusCode::kInvalidArgument, "items[1].object"},
      {"inverted validity",
       [&] {
         return add(edited([](auto& i) { i.mutable_valid_to()->set_seconds(kDay1Seconds - 1); }));
       },
       absl::StatusCode::kInvalidArgument, "items[1].valid_to"},
      {"no time", [&] { return add(edited([](auto& i) { i.clear_valid_from(); })); },
       absl::StatusCode::kInvalidArgument, "items[1].valid_from"},
      {"bad timestamp",
       [&] { return add(edited([](auto& i) { i.mutable_learned_at()->set_nanos(-5); })); },
       absl::StatusCode::kInvalidArgument, "items[1].learned_at"},
      {"wrong dims", [&] { return add(edited([](auto& i) { i.add_text_embedding(1.0f); })); },
       absl::StatusCode::kInvalidArgument, "items[1].text_embedding"},
      {"NaN embedding",
       [&] {
         return add(edited([&](auto& i) {
           for (int d = 0; d < 384; ++d) i.add_text_embedding(d == 7 ? nan : 0.1f);
         }));
       },
       absl::StatusCode::kInvalidArgument, "items[1].text_embedding"},
      {"NaN confidence", [&] { return add(edited([&](auto& i) { i.set_confidence(nan); })); },
       absl::StatusCode::kInvalidArgument, "items[1].confidence"},
      {"assigned item id", [&] { return add(edited([](auto& i) { i.set_item_id(4); })); },
       absl::StatusCode::kInvalidArgument, "items[1].item_id"},
      {"oversized batch",
       [&] { return add(std::vector<v1::KnowledgeItem>(51, Item("Bob", "likes", "Dan"))); },
       absl::StatusCode::kResourceExhausted, "items"},
      {"node without name", [&] { return nodes([](v1::Node&) {}); },
       absl::StatusCode::kInvalidArgument, "nodes[1].name"},
      {"node at infinity",
       [&] {
         return nodes([](v1::Node& n) {
           n.set_name("Far");
           n.mutable_location()->set_x(std::numeric_limits<double>::infinity());
         });
       },
       absl::StatusCode::kInvalidArgument, "nodes[1].location"},
      {"node seen backwards",
       [&] {
         return nodes([](v1::Node& n) {
           n.set_name("Odd");
           n.mutable_first_seen()->set_seconds(kDay1Seconds);
           n.mutable_last_seen()->set_seconds(kDay1Seconds - 10);
         });
       },
       absl::StatusCode::kInvalidArgument, "nodes[1].last_seen"},
      {"unknown node get",
       [&] {
         v1::GetNodeRequest r;
         r.set_agent_id("alice");
         r.set_name("Zed");
         return client_->GetNode(r).status();
       },
       absl::StatusCode::kNotFound, "Zed"},
      {"unknown node delete",
       [&] {
         v1::DeleteNodeRequest r;
         r.set_agent_id("alice");
         r.set_name("Zed");
         return client_->DeleteNode(r).status();
       },
       absl::StatusCode::kNotFound, "Zed"},
      {"query without text",
       [&] {
         v1::QueryKnowledgeRequest r;
         r.set_agent_id("alice");
         r.set_top_k(3);
         return client_->QueryKnowledge(r).status();
       },
       absl::StatusCode::kInvalidArgument, "text"},
      {"query top_k zero",
       [&] {
         v1::QueryKnowledgeRequest r;
         r.set_agent_id("alice");
         r.set_text("cafe");
         return client_->QueryKnowledge(r).status();
       },
       absl::StatusCode::kInvalidArgument, "top_k"},
      {"query wrong dims",
       [&] {
         v1::QueryKnowledgeRequest r;
         r.set_agent_id("alice");
         r.add_text_embedding(1.0f);
         r.set_top_k(3);
         return client_->QueryKnowledge(r).status();
       },
       absl::StatusCode::kInvalidArgument, "text_embedding"},
      {"neighbours too deep",
       [&] {
         v1::NeighborsRequest r;
         r.set_agent_id("alice");
         r.set_name("Bob");
         r.set_hops(100);
         return client_->Neighbors(r).status();
       },
       absl::StatusCode::kResourceExhausted, "hops"},
      {"multi-hop unknown seed",
       [&] {
         v1::MultiHopRequest r = MeetingQuestion();
         r.add_seeds("Zed");
         return client_->MultiHop(r).status();
       },
       absl::StatusCode::kNotFound, "seeds[0]"},
      {"multi-hop negative weight",
       [&] {
         v1::MultiHopRequest r = MeetingQuestion();
         r.mutable_weights()->set_graph(-1);
         return client_->MultiHop(r).status();
       },
       absl::StatusCode::kInvalidArgument, "weights.graph"},
      {"multi-hop restart of one",
       [&] {
         v1::MultiHopRequest r = MeetingQuestion();
         r.set_restart_probability(1.0);
         return client_->MultiHop(r).status();
       },
       absl::StatusCode::kInvalidArgument, "restart_probability"},
      {"history without predicate",
       [&] {
         v1::HistoryRequest r;
         r.set_agent_id("alice");
         r.set_subject("Bob");
         return client_->History(r).status();
       },
       absl::StatusCode::kInvalidArgument, "predicate"},
      {"list page too large",
       [&] {
         v1::ListNodesRequest r;
         r.set_agent_id("alice");
         r.set_page_size(100000);
         return client_->ListNodes(r).status();
       },
       absl::StatusCode::kResourceExhausted, "page_size"},
      {"seed not JSON",
       [&] {
         v1::ImportSeedKnowledgeRequest r;
         r.set_agent_id("alice");
         r.set_json("{");
         r.mutable_time()->set_seconds(kDay1Seconds);
         return client_->ImportSeedKnowledge(r).status();
       },
       absl::StatusCode::kInvalidArgument, "json"},
      {"seed without time",
       [&] {
         v1::ImportSeedKnowledgeRequest r;
         r.set_agent_id("alice");
         r.set_json(R"({"name": "Zed"})");
         return client_->ImportSeedKnowledge(r).status();
       },
       absl::StatusCode::kInvalidArgument, "time"},
      {"context without time",
       [&] {
         v1::ContextRequest r;
         r.set_agent_id("alice");
         r.set_text("party");
         return client_->Context(r).status();
       },
       absl::StatusCode::kInvalidArgument, "time"},
      {"context without text",
       [&] {
         v1::ContextRequest r;
         r.set_agent_id("alice");
         r.mutable_time()->set_seconds(kDay1Seconds);
         return client_->Context(r).status();
       },
       absl::StatusCode::kInvalidArgument, "text"},
  };
  for (const Case& c : cases) {
    const absl::Status s = c.call();
    EXPECT_EQ(s.code(), c.code) << c.name << ": " << s;
    EXPECT_NE(s.message().find(c.field), std::string::npos) << c.name << ": " << s;
  }
  EXPECT_EQ(count_items(), items_before);
  v1::GetNodeRequest get;
  get.set_agent_id("alice");
  get.set_name("Fine Place");
  EXPECT_EQ(client_->GetNode(get).status().code(), absl::StatusCode::kNotFound);
  get.set_name("Zed");
  EXPECT_EQ(client_->GetNode(get).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace ella::server
