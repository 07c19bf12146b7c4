#include "ella/engine/semantic/semantic_store.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "ella/engine/episodic/episodic_store.h"
#include "engine_fixture.h"

namespace ella::engine {
namespace {

using ::ella::testing::EngineTest;
using ::ella::testing::kDay1;
using ::ella::testing::kHour;

KnowledgeItem MakeItem(const std::string& subject, const std::string& predicate,
                       const std::string& object, const std::string& text, TimeMicros from) {
  KnowledgeItem item;
  item.subject = subject;
  item.predicate = predicate;
  item.object = object;
  item.text = text;
  item.valid_from = from;
  return item;
}

SemanticNode MakeNode(const std::string& name, const std::string& type,
                      const std::string& description = "") {
  SemanticNode node;
  node.name = name;
  node.type = type;
  node.description = description;
  return node;
}

class SemanticStoreTest : public EngineTest {
 protected:
  void SetUp() override {
    limits_.max_knowledge_per_batch = 20;
    limits_.max_top_k = 50;
    limits_.max_hops = 4;
    EngineTest::SetUp();
    CreateAgent("alice");
  }

  SemanticStore& store() { return engine_->semantic(); }

  void Nodes(std::vector<SemanticNode> nodes) {
    auto done = store().UpsertNodes("alice", std::move(nodes));
    ASSERT_TRUE(done.ok()) << done.status();
  }

  AddKnowledgeResult Add(std::vector<KnowledgeItem> items, bool create = true) {
    absl::StatusOr<AddKnowledgeResult> added =
        store().AddKnowledge("alice", std::move(items), create);
    EXPECT_TRUE(added.ok()) << added.status();
    return added.ok() ? *added : AddKnowledgeResult{};
  }

  std::vector<std::string> ObjectsAsOf(const std::string& predicate, std::optional<TimeMicros> at,
                                       std::optional<TimeMicros> known_at = std::nullopt) {
    KnowledgeQuery q;
    q.text = "where does Bob live";
    q.top_k = 50;
    q.filter.predicates = {predicate};
    q.filter.valid_at = at;
    q.filter.known_at = known_at;
    absl::StatusOr<KnowledgeResult> r = store().Query("alice", q);
    EXPECT_TRUE(r.ok()) << r.status();
    std::vector<std::string> objects;
    if (r.ok()) {
      for (const ScoredKnowledge& s : r->results) objects.push_back(s.item.object);
      std::sort(objects.begin(), objects.end());
    }
    return objects;
  }

  /// Items stored for the agent, whatever their validity.
  size_t ItemCount() {
    KnowledgeQuery q;
    q.text = "anything";
    q.top_k = 1;
    q.filter.any_validity = true;
    absl::StatusOr<KnowledgeResult> r = store().Query("alice", q);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? r->candidates : 0;
  }

  /// The community of the multi-hop case: Bob's group meets at the Old Cafe, another group at
  /// the Library; no item mentions both Bob and the Old Cafe.
  void BuildCommunity() {
    Nodes({MakeNode("Bob", "agent"), MakeNode("Alice", "agent"), MakeNode("Dan", "agent"),
           MakeNode("Carol", "agent"), MakeNode("Red Team", "group"),
           MakeNode("Blue Team", "group"), MakeNode("Old Cafe", "place"),
           MakeNode("Library", "place"), MakeNode("Bob's House", "place")});
    Add({MakeItem("Bob", "member_of", "Red Team", "Bob is a member of Red Team.", kDay1),
         MakeItem("Alice", "member_of", "Red Team", "Alice is a member of Red Team.", kDay1),
         MakeItem("Dan", "member_of", "Red Team", "Dan is a member of Red Team.", kDay1),
         MakeItem("Carol", "member_of", "Blue Team", "Carol is a member of Blue Team.", kDay1),
         MakeItem("Red Team", "meets_at", "Old Cafe", "Red Team meets at the Old Cafe.", kDay1),
         MakeItem("Blue Team", "meets_at", "Library", "Blue Team meets at the Library.", kDay1),
         MakeItem("Bob", "lives_at", "Bob's House", "Bob lives at Bob's House.", kDay1)});
    KnowledgeItem jazz;
    jazz.subject = "Bob";
    jazz.predicate = "likes";
    jazz.object_literal = "jazz";
    jazz.valid_from = kDay1;
    Add({jazz});
  }
};

TEST_F(SemanticStoreTest, FunctionalPredicateClosesTheOldValueInsteadOfDeletingIt) {
  ASSERT_TRUE(store().DeclarePredicates("alice", {{"lives_at", true}}).ok());
  const AddKnowledgeResult first =
      Add({MakeItem("Bob", "lives_at", "Elm Street", "Bob lives on Elm Street.", kDay1)});
  const AddKnowledgeResult second = Add(
      {MakeItem("Bob", "lives_at", "Oak Avenue", "Bob moved to Oak Avenue.", kDay1 + 10 * kHour)});
  EXPECT_EQ(second.closed_item_ids, first.item_ids);

  EXPECT_EQ(ObjectsAsOf("lives_at", kDay1 + kHour), std::vector<std::string>{"Elm Street"});
  EXPECT_EQ(ObjectsAsOf("lives_at", kDay1 + 11 * kHour), std::vector<std::string>{"Oak Avenue"});
  EXPECT_EQ(ObjectsAsOf("lives_at", std::nullopt), std::vector<std::string>{"Oak Avenue"});
  EXPECT_TRUE(ObjectsAsOf("lives_at", kDay1 - kHour).empty());

  absl::StatusOr<std::vector<KnowledgeItem>> history = store().History("alice", "bob", "lives_at");
  ASSERT_TRUE(history.ok()) << history.status();
  ASSERT_EQ(history->size(), 2u);
  EXPECT_EQ((*history)[0].object, "Elm Street");
  EXPECT_EQ((*history)[0].valid_to, kDay1 + 10 * kHour);
  EXPECT_EQ((*history)[0].superseded_by, second.item_ids[0]);
  EXPECT_EQ((*history)[1].object, "Oak Avenue");
  EXPECT_FALSE((*history)[1].valid_to.has_value());
}

TEST_F(SemanticStoreTest, LateValueSlotsIntoTheSuccessionAndKnownAtSeesThePast) {
  ASSERT_TRUE(store().DeclarePredicates("alice", {{"party_time", true}}).ok());
  KnowledgeItem a = MakeItem("Party", "party_time", "", "The party is at 3 pm.", kDay1);
  a.object.clear();
  a.object_literal = "15:00";
  KnowledgeItem c = a;
  c.object_literal = "17:00";
  c.text = "The party moved to 5 pm.";
  c.valid_from = kDay1 + 4 * kHour;
  Add({a, c});
  // Learned last, valid in between: it closes the first value and is closed by the third.
  KnowledgeItem b = a;
  b.object_literal = "16:00";
  b.text = "The party moved to 4 pm.";
  b.valid_from = kDay1 + 2 * kHour;
  b.learned_at = kDay1 + 6 * kHour;
  Add({b});

  absl::StatusOr<std::vector<KnowledgeItem>> history =
      store().History("alice", "party", "party_time");
  ASSERT_TRUE(history.ok()) << history.status();
  ASSERT_EQ(history->size(), 3u);
  EXPECT_EQ((*history)[0].object_literal, "15:00");
  EXPECT_EQ((*history)[0].valid_to, kDay1 + 2 * kHour);
  EXPECT_EQ((*history)[1].object_literal, "16:00");
  EXPECT_EQ((*history)[1].valid_to, kDay1 + 4 * kHour);
  EXPECT_EQ((*history)[2].object_literal, "17:00");

  KnowledgeQuery q;
  q.text = "when is the party";
  q.top_k = 10;
  q.filter.valid_at = kDay1 + 3 * kHour;
  absl::StatusOr<KnowledgeResult> now = store().Query("alice", q);
  ASSERT_TRUE(now.ok());
  ASSERT_EQ(now->results.size(), 1u);
  EXPECT_EQ(now->results[0].item.object_literal, "16:00");
  // Before the late item was learned, 3 pm was believed valid until 5 pm.
  q.filter.known_at = kDay1 + 5 * kHour;
  absl::StatusOr<KnowledgeResult> then = store().Query("alice", q);
  ASSERT_TRUE(then.ok());
  ASSERT_EQ(then->results.size(), 1u);
  EXPECT_EQ(then->results[0].item.object_literal, "15:00");
}

TEST_F(SemanticStoreTest, NonFunctionalPredicatesKeepEveryValue) {
  Add({MakeItem("Bob", "likes", "Jazz Club", "Bob likes the Jazz Club.", kDay1),
       MakeItem("Bob", "likes", "Old Cafe", "Bob likes the Old Cafe.", kDay1 + kHour)});
  EXPECT_EQ(ObjectsAsOf("likes", kDay1 + 2 * kHour),
            (std::vector<std::string>{"Jazz Club", "Old Cafe"}));
}

TEST_F(SemanticStoreTest, RepeatingAKnownFactAddsNothing) {
  ASSERT_TRUE(store().DeclarePredicates("alice", {{"lives_at", true}}).ok());
  KnowledgeItem jazz;
  jazz.subject = "Bob";
  jazz.predicate = "likes";
  jazz.object_literal = std::string(300, 'j');  // longer than the graph keeps of a literal
  jazz.valid_from = kDay1;
  const AddKnowledgeResult first =
      Add({MakeItem("Bob", "likes", "Jazz Club", "Bob likes the Jazz Club.", kDay1),
           MakeItem("Bob", "lives_at", "Elm Street", "Bob lives on Elm Street.", kDay1), jazz});
  ASSERT_EQ(first.item_ids.size(), 3u);
  EXPECT_EQ(first.unchanged_items, 0u);
  const size_t items = ItemCount();

  // The same facts, later and with other words, plus one repeated inside the batch.
  KnowledgeItem other_literal = jazz;
  other_literal.object_literal.back() = 'k';
  const AddKnowledgeResult again =
      Add({MakeItem("Bob", "likes", "Jazz Club", "He likes jazz clubs.", kDay1 + kHour),
           MakeItem("bob", "lives_at", "elm street", "", kDay1 + kHour), jazz, other_literal,
           other_literal});
  EXPECT_EQ(again.unchanged_items, 4u);
  EXPECT_TRUE(again.closed_item_ids.empty());
  ASSERT_EQ(again.item_ids.size(), 5u);
  EXPECT_EQ(std::vector<uint64_t>(again.item_ids.begin(), again.item_ids.begin() + 3),
            first.item_ids);
  EXPECT_EQ(again.item_ids[4], again.item_ids[3]);  // the new literal, once
  EXPECT_EQ(ItemCount(), items + 1);
  absl::StatusOr<std::vector<KnowledgeItem>> history = store().History("alice", "bob", "lives_at");
  ASSERT_TRUE(history.ok()) << history.status();
  ASSERT_EQ(history->size(), 1u);
  EXPECT_FALSE((*history)[0].valid_to.has_value());

  // Validity that does not overlap is another fact: Bob had liked the club before, too.
  KnowledgeItem before = MakeItem("Bob", "likes", "Jazz Club", "", kDay1 - 10 * kHour);
  before.valid_to = kDay1 - 5 * kHour;
  EXPECT_EQ(Add({before}).unchanged_items, 0u);
  EXPECT_EQ(ItemCount(), items + 2);
}

TEST_F(SemanticStoreTest, MultiHopFindsWhereBobsGroupMeets) {
  BuildCommunity();
  MultiHopQuery q;
  q.text = "Where does Bob's group meet?";
  q.top_k = 5;
  q.filter.valid_at = kDay1 + kHour;
  absl::StatusOr<MultiHopResult> r = store().MultiHop("alice", q);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->seeds, std::vector<std::string>{"bob"});
  ASSERT_FALSE(r->results.empty());
  EXPECT_EQ(r->results[0].item.subject, "Red Team");
  EXPECT_EQ(r->results[0].item.object, "Old Cafe");
  // Similarity alone prefers neither meeting item; the walk is what separates them.
  double library_score = -1.0;
  for (const ScoredKnowledge& s : r->results) {
    if (s.item.object == "Library") library_score = s.score;
  }
  EXPECT_LT(library_score, r->results[0].score);
  // The group is the node most reached from Bob; the seed itself is not listed.
  ASSERT_FALSE(r->nodes.empty());
  EXPECT_EQ(r->nodes[0].first.name, "Red Team");
  for (const auto& [node, mass] : r->nodes) EXPECT_NE(node.key, "bob");

  // Without the walk (similarity only) the Library is as good an answer as the Old Cafe.
  KnowledgeQuery plain;
  plain.text = "Where does the group meet?";
  plain.top_k = 2;
  absl::StatusOr<KnowledgeResult> flat = store().Query("alice", plain);
  ASSERT_TRUE(flat.ok());
  ASSERT_EQ(flat->results.size(), 2u);
  EXPECT_NEAR(flat->results[0].similarity, flat->results[1].similarity, 0.2);
}

TEST_F(SemanticStoreTest, MultiHopSeedsFromSimilarityWhenNoNameIsMentioned) {
  BuildCommunity();
  MultiHopQuery q;
  q.text = "jazz lovers";
  q.top_k = 3;
  absl::StatusOr<MultiHopResult> r = store().MultiHop("alice", q);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->seeds.empty());
  ASSERT_FALSE(r->results.empty());
  EXPECT_EQ(r->results[0].item.object_literal, "jazz");
  MultiHopQuery unknown;
  unknown.seeds = {"Nobody"};
  unknown.text = "x";
  EXPECT_EQ(store().MultiHop("alice", unknown).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SemanticStoreTest, NeighborsWithinHopsAreExact) {
  BuildCommunity();
  NeighborsQuery q;
  q.name = "Bob";
  q.hops = 1;
  absl::StatusOr<NeighborsResult> one = store().Neighbors("alice", q);
  ASSERT_TRUE(one.ok()) << one.status();
  std::vector<std::pair<std::string, uint32_t>> nodes;
  for (const auto& [node, d] : one->nodes) nodes.emplace_back(node.name, d);
  EXPECT_EQ(nodes, (std::vector<std::pair<std::string, uint32_t>>{
                       {"Bob", 0}, {"Bob's House", 1}, {"Red Team", 1}}));
  std::vector<std::string> texts;
  for (const KnowledgeItem& i : one->items) texts.push_back(i.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"Bob is a member of Red Team.",
                                             "Bob lives at Bob's House.", "Bob likes jazz."}));

  q.hops = 2;
  absl::StatusOr<NeighborsResult> two = store().Neighbors("alice", q);
  ASSERT_TRUE(two.ok());
  nodes.clear();
  for (const auto& [node, d] : two->nodes) nodes.emplace_back(node.name, d);
  EXPECT_EQ(nodes, (std::vector<std::pair<std::string, uint32_t>>{{"Bob", 0},
                                                                  {"Bob's House", 1},
                                                                  {"Red Team", 1},
                                                                  {"Alice", 2},
                                                                  {"Dan", 2},
                                                                  {"Old Cafe", 2}}));
  EXPECT_EQ(two->items.size(), 6u);  // Bob's three and Red Team's three others
  EXPECT_FALSE(two->truncated);

  q.max_nodes = 2;
  absl::StatusOr<NeighborsResult> capped = store().Neighbors("alice", q);
  ASSERT_TRUE(capped.ok());
  EXPECT_EQ(capped->nodes.size(), 2u);
  EXPECT_TRUE(capped->truncated);

  q.max_nodes = 0;
  q.filter.predicates = {"member_of"};
  absl::StatusOr<NeighborsResult> members = store().Neighbors("alice", q);
  ASSERT_TRUE(members.ok());
  EXPECT_EQ(members->nodes.size(), 4u);  // Bob, Red Team, Alice, Dan
}

TEST_F(SemanticStoreTest, ExactQueryMatchesTheReference) {
  std::mt19937 rng(7);
  const std::vector<std::string> words = {"cafe",  "party", "music", "bread", "park", "train",
                                          "group", "meet",  "book",  "paint", "shop", "river"};
  std::vector<KnowledgeItem> batch;
  for (int i = 0; i < 600; ++i) {
    std::string text = "item";
    for (int w = 0; w < 4; ++w) text += " " + words[rng() % words.size()];
    KnowledgeItem item = MakeItem("Agent " + std::to_string(i % 37), i % 3 ? "knows" : "likes",
                                  "Thing " + std::to_string(i % 53), text, kDay1 + i);
    item.source = i % 2 ? KnowledgeSource::kConversation : KnowledgeSource::kObservation;
    batch.push_back(item);
    if (batch.size() == 20) {
      Add(std::move(batch));
      batch.clear();
    }
  }
  for (const char* text : {"cafe party", "music in the park", "river train book shop"}) {
    for (int variant = 0; variant < 2; ++variant) {
      KnowledgeQuery q;
      q.text = text;
      q.top_k = 25;
      if (variant == 1) {
        q.filter.predicates = {"likes"};
        q.filter.sources = {KnowledgeSource::kConversation};
      }
      absl::StatusOr<KnowledgeResult> fast = store().Query("alice", q);
      absl::StatusOr<KnowledgeResult> ref = store().QueryReference("alice", q);
      ASSERT_TRUE(fast.ok() && ref.ok());
      EXPECT_EQ(fast->candidates, ref->candidates);
      ASSERT_EQ(fast->results.size(), ref->results.size());
      for (size_t i = 0; i < ref->results.size(); ++i) {
        EXPECT_EQ(fast->results[i].item.item_id, ref->results[i].item.item_id) << text << i;
        EXPECT_EQ(fast->results[i].similarity, ref->results[i].similarity);
      }
    }
  }
}

TEST_F(SemanticStoreTest, EverythingSurvivesARestart) {
  ASSERT_TRUE(store().DeclarePredicates("alice", {{"lives_at", true}}).ok());
  BuildCommunity();
  const AddKnowledgeResult moved =
      Add({MakeItem("Bob", "lives_at", "Oak Avenue", "Bob moved to Oak Avenue.", kDay1 + kHour)});
  ASSERT_EQ(moved.closed_item_ids.size(), 1u);
  MultiHopQuery q;
  q.text = "Where does Bob's group meet?";
  q.top_k = 3;
  absl::StatusOr<MultiHopResult> before = store().MultiHop("alice", q);
  ASSERT_TRUE(before.ok());

  Reopen();
  absl::StatusOr<MultiHopResult> after = store().MultiHop("alice", q);
  ASSERT_TRUE(after.ok()) << after.status();
  ASSERT_EQ(after->results.size(), before->results.size());
  for (size_t i = 0; i < after->results.size(); ++i) {
    EXPECT_EQ(after->results[i].item.item_id, before->results[i].item.item_id);
    EXPECT_EQ(after->results[i].score, before->results[i].score);
  }
  // The declaration and the id counter survived too.
  const AddKnowledgeResult again =
      Add({MakeItem("Bob", "lives_at", "Pine Road", "Bob moved to Pine Road.", kDay1 + 2 * kHour)});
  EXPECT_EQ(again.closed_item_ids, moved.item_ids);
  EXPECT_GT(again.item_ids[0], moved.item_ids[0]);
  absl::StatusOr<SemanticNode> node = store().GetNode("alice", "red team");
  ASSERT_TRUE(node.ok());
  EXPECT_EQ(node->name, "Red Team");
  EXPECT_EQ(node->type, "group");
  EXPECT_EQ(node->item_count, 4u);
}

TEST_F(SemanticStoreTest, UpsertMergesAndDeleteRemovesItems) {
  SemanticNode cafe = MakeNode("Old Cafe", "place", "Coffee and cake.");
  cafe.attributes = {{"building", "Block 4"}};
  cafe.first_seen = kDay1 + kHour;
  Nodes({cafe});
  SemanticNode update;
  update.name = "old cafe";
  update.attributes = {{"opens", "8:00"}};
  update.last_seen = kDay1 + 3 * kHour;
  absl::StatusOr<std::pair<std::vector<SemanticNode>, uint32_t>> merged =
      store().UpsertNodes("alice", {update});
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(merged->second, 0u);
  const SemanticNode& m = merged->first[0];
  EXPECT_EQ(m.type, "place");
  EXPECT_EQ(m.description, "Coffee and cake.");
  EXPECT_EQ(m.attributes.size(), 2u);
  EXPECT_EQ(m.first_seen, kDay1 + kHour);
  EXPECT_EQ(m.last_seen, kDay1 + 3 * kHour);
  EXPECT_FALSE(m.text_embedding.empty());

  BuildCommunity();
  absl::StatusOr<uint64_t> deleted = store().DeleteNode("alice", "Red Team");
  ASSERT_TRUE(deleted.ok());
  EXPECT_EQ(*deleted, 4u);
  EXPECT_EQ(store().GetNode("alice", "Red Team").status().code(), absl::StatusCode::kNotFound);
  Reopen();
  EXPECT_EQ(store().GetNode("alice", "Red Team").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(ItemCount(), 4u);
  absl::StatusOr<NodePage> page = store().ListNodes("alice", {"place"}, 2, "");
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->nodes.size(), 2u);
  EXPECT_EQ(page->nodes[0].key, "bob s house");
  absl::StatusOr<NodePage> rest = store().ListNodes("alice", {"place"}, 2, page->next_page_token);
  ASSERT_TRUE(rest.ok());
  ASSERT_EQ(rest->nodes.size(), 1u);
  EXPECT_EQ(rest->nodes[0].key, "old cafe");
  EXPECT_TRUE(rest->next_page_token.empty());
}

TEST_F(SemanticStoreTest, BadInputIsRejectedAndWritesNothing) {
  BuildCommunity();
  const size_t before = ItemCount();
  const auto code = [&](std::vector<KnowledgeItem> items, bool create = false) {
    return store().AddKnowledge("alice", std::move(items), create).status();
  };
  const KnowledgeItem good = MakeItem("Bob", "knows", "Alice", "", kDay1);
  EXPECT_EQ(store().AddKnowledge("nobody", {good}, false).status().code(),
            absl::StatusCode::kNotFound);
  absl::Status unknown = code({good, MakeItem("Bob", "knows", "Zed", "", kDay1)});
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(unknown.message().find("items[1].object"), std::string::npos) << unknown;
  KnowledgeItem empty_name = good;
  empty_name.subject = "...";
  EXPECT_EQ(code({good, empty_name}).code(), absl::StatusCode::kInvalidArgument);
  KnowledgeItem inverted = good;
  inverted.valid_to = kDay1 - 1;
  absl::Status s = code({good, inverted});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("items[1].valid_to"), std::string::npos) << s;
  KnowledgeItem wrong_dim = good;
  wrong_dim.text_embedding = {1.0f, 2.0f};
  EXPECT_EQ(code({wrong_dim}).code(), absl::StatusCode::kInvalidArgument);
  KnowledgeItem nan = good;
  nan.text_embedding.assign(384, 0.1f);
  nan.text_embedding[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(code({nan}).code(), absl::StatusCode::kInvalidArgument);
  KnowledgeItem bad_confidence = good;
  bad_confidence.confidence = 1.5f;
  EXPECT_EQ(code({bad_confidence}).code(), absl::StatusCode::kInvalidArgument);
  KnowledgeItem both = good;
  both.object_literal = "x";
  EXPECT_EQ(code({both}).code(), absl::StatusCode::kInvalidArgument);
  KnowledgeItem no_time = good;
  no_time.valid_from.reset();
  EXPECT_EQ(code({no_time}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(std::vector<KnowledgeItem>(21, good)).code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(ItemCount(), before);
  EXPECT_EQ(store().GetNode("alice", "Zed").status().code(), absl::StatusCode::kNotFound);

  NeighborsQuery deep;
  deep.name = "Bob";
  deep.hops = 5;
  EXPECT_EQ(store().Neighbors("alice", deep).status().code(), absl::StatusCode::kResourceExhausted);
  deep.name = "Nobody";
  deep.hops = 1;
  EXPECT_EQ(store().Neighbors("alice", deep).status().code(), absl::StatusCode::kNotFound);
  KnowledgeQuery q;
  q.text = "x";
  q.top_k = 0;
  EXPECT_EQ(store().Query("alice", q).status().code(), absl::StatusCode::kInvalidArgument);
  q.top_k = 1;
  q.text_embedding = {1.0f};
  EXPECT_EQ(store().Query("alice", q).status().code(), absl::StatusCode::kInvalidArgument);
  SemanticNode nameless = MakeNode("", "place");
  EXPECT_EQ(store().UpsertNodes("alice", {MakeNode("Fine", "place"), nameless}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(store().GetNode("alice", "Fine").status().code(), absl::StatusCode::kNotFound);
  SemanticNode bad_location = MakeNode("Far", "place");
  bad_location.location = Vec3{std::numeric_limits<double>::infinity(), 0, 0};
  EXPECT_EQ(store().UpsertNodes("alice", {bad_location}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(SemanticStoreTest, SeedImportBuildsTheGraphAndNamesBadPaths) {
  const std::string seed = R"({
    "name": "Elizabeth Mensah", "description": "A nurse who loves gardening.",
    "living_place": "Maple Apartments",
    "known_places": [
      {"name": "Maple Apartments", "building": "Block 7", "type": "accommodation",
       "location": [12.5, -3.0, 0.0]},
      {"name": "Sunrise Bakery", "type": "food", "location": [40, 8]}],
    "familiar_agents": [{"name": "Kofi Boateng", "relation": "neighbour"}],
    "groups": [{"name": "Green Thumbs", "description": "Community gardeners.",
                "place": "Riverside Garden", "members": ["Elizabeth Mensah", "Kofi Boateng"]}],
    "knowledge": [{"predicate": "works_at", "object": "City Hospital",
                   "text": "Elizabeth works at City Hospital."}]})";
  absl::StatusOr<SeedImportResult> imported = store().ImportSeed("alice", seed, kDay1);
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->items, 9u);
  const size_t items = ItemCount();
  // The same document again, an hour later: every fact is known, nothing is added or closed.
  absl::StatusOr<SeedImportResult> again = store().ImportSeed("alice", seed, kDay1 + kHour);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->items, 0u);
  EXPECT_EQ(again->unchanged_items, 9u);
  EXPECT_EQ(ItemCount(), items);
  absl::StatusOr<std::vector<KnowledgeItem>> lives =
      store().History("alice", "Elizabeth Mensah", "lives_at");
  ASSERT_TRUE(lives.ok()) << lives.status();
  ASSERT_EQ(lives->size(), 1u);
  EXPECT_FALSE((*lives)[0].valid_to.has_value());  // not closed by its own repetition
  absl::StatusOr<SemanticNode> place = store().GetNode("alice", "maple apartments");
  ASSERT_TRUE(place.ok());
  EXPECT_EQ(place->type, "place");
  EXPECT_EQ(place->attributes.at("place_type"), "accommodation");
  ASSERT_TRUE(place->location.has_value());
  EXPECT_EQ(place->location->x, 12.5);

  MultiHopQuery q;
  q.text = "Where do the Green Thumbs meet?";
  q.top_k = 3;
  q.filter.valid_at = kDay1 + kHour;
  absl::StatusOr<MultiHopResult> r = store().MultiHop("alice", q);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_FALSE(r->results.empty());
  EXPECT_EQ(r->results[0].item.object, "Riverside Garden");

  for (const auto& [doc, path] : std::vector<std::pair<std::string, std::string>>{
           {"not json", "json"},
           {R"({"description": "no name"})", "json.name"},
           {R"({"name": "A", "known_places": [{"name": "P", "location": [1]}]})",
            "json.known_places[0].location"},
           {R"({"name": "A", "groups": [{"name": "G", "members": [""]}]})",
            "json.groups[0].members[0]"}}) {
    absl::Status s = store().ImportSeed("alice", doc, kDay1).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << doc;
    EXPECT_NE(s.message().find(path), std::string::npos) << s;
  }
}

TEST_F(SemanticStoreTest, EventsLinkToNodesByName) {
  BuildCommunity();
  Event a = MakeEvent(kDay1, 0, 0, "Met Bob at the cafe.");
  a.names = {"Bob", "Old Cafe"};
  Event b = MakeEvent(kDay1 + kHour, 0, 0, "Saw Carol.");
  b.names = {"carol"};
  Event c = MakeEvent(kDay1 + 2 * kHour, 0, 0, "Bob again.");
  c.names = {"bob"};
  absl::StatusOr<std::vector<uint64_t>> ids = engine_->episodic().AddEvents("alice", {a, b, c});
  ASSERT_TRUE(ids.ok());
  absl::StatusOr<std::vector<uint64_t>> bob = store().EventsNaming("alice", "BOB", 10);
  ASSERT_TRUE(bob.ok());
  EXPECT_EQ(*bob, (std::vector<uint64_t>{(*ids)[2], (*ids)[0]}));

  ContextQuery ctx;
  ctx.time = kDay1 + 3 * kHour;
  ctx.location = Vec3{0, 0, 0};
  ctx.text = "Where does Bob's group meet?";
  ctx.top_events = 2;
  ctx.top_items = 2;
  absl::StatusOr<ContextResult> context = engine_->Context("alice", ctx);
  ASSERT_TRUE(context.ok()) << context.status();
  EXPECT_EQ(context->events.size(), 2u);
  ASSERT_EQ(context->items.size(), 2u);
  EXPECT_EQ(context->items[0].item.object, "Old Cafe");
  EXPECT_EQ(context->seeds, std::vector<std::string>{"bob"});
}

}  // namespace
}  // namespace ella::engine

namespace ella::engine {
namespace {

class SemanticQuotaTest : public ::ella::testing::EngineTest {
 protected:
  void SetUp() override {
    limits_.max_bytes_per_agent = 40000;  // a few dozen items with 384-d embeddings
    EngineTest::SetUp();
    CreateAgent("alice");
  }
};

TEST_F(SemanticQuotaTest, KnowledgeCountsTowardsTheByteQuotaAndDeletesFreeIt) {
  SemanticStore& store = engine_->semantic();
  size_t added = 0;
  absl::Status refused;
  for (int i = 0; i < 100 && refused.ok(); ++i) {
    KnowledgeItem item =
        MakeItem("Bob", "likes", "Thing " + std::to_string(i), "", ::ella::testing::kDay1);
    absl::StatusOr<AddKnowledgeResult> r = store.AddKnowledge("alice", {item}, true);
    refused = r.status();
    if (r.ok()) ++added;
  }
  ASSERT_EQ(refused.code(), absl::StatusCode::kResourceExhausted) << refused;
  EXPECT_NE(refused.message().find("max-bytes-per-agent"), std::string::npos);
  EXPECT_GT(added, 5u);
  // Events share the quota.
  EXPECT_EQ(engine_->episodic()
                .AddEvents("alice", {MakeEvent(::ella::testing::kDay1, 0, 0, "a long day")})
                .status()
                .code(),
            absl::StatusCode::kResourceExhausted);
  // The accounting is rebuilt at start-up, and deleting knowledge frees room.
  Reopen();
  KnowledgeItem more = MakeItem("Bob", "likes", "Cake", "", ::ella::testing::kDay1);
  EXPECT_EQ(engine_->semantic().AddKnowledge("alice", {more}, true).status().code(),
            absl::StatusCode::kResourceExhausted);
  ASSERT_TRUE(engine_->semantic().DeleteNode("alice", "Bob").ok());
  EXPECT_TRUE(engine_->semantic().AddKnowledge("alice", {more}, true).ok());
}

}  // namespace
}  // namespace ella::engine
