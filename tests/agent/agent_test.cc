// The Ella agent end to end: real ella-sim (Simulation behind its gRPC service) and a real
// ella-memory-server on loopback, agents with the rules backbone.
#include "ella/agent/agent.h"

#include <gtest/gtest.h>

#include "community_fixture.h"
#include "sim_test_towns.h"
#include "town_generator.h"

namespace ella::agent::testing {
namespace {

namespace v1 = ::ella::memory::v1;
using ::ella::sim::Building;
using ::ella::sim::Place;
using ::ella::sim::PlaceType;

/// TinyTown with Bob living across the street from Ann (they start outdoors facing each other,
/// 18 m apart, and stay out until the rules backbone's day starts at 07:00), Ann knowing where
/// Corner Market is and Bob not, and Ann's group hosting a party there at 06:54 (the clock
/// starts at 06:50).
sim::Town PartyTown() {
  sim::Town t = sim::testing::TinyTown();
  t.start_time = "2024-06-03T06:50:00";
  t.buildings.push_back(
      Building{"Oak House", {{60, 60}, {70, 70}}, 10, 1, {180, 200, 120}, {65, 59}, 2});
  t.places.push_back(Place{"Oak House", PlaceType::kAccommodation, 3, "a home", {}});
  t.characters[sim::testing::kAnn].known_places = {"Elm House", "Corner Market"};
  t.characters[sim::testing::kAnn].community_goal =
      "Your group Club hosts a party at Corner Market from 06:54 to 07:24 today. Go around town "
      "and invite as many people from outside your group as you can.";
  t.characters[sim::testing::kBob].residence = "Oak House";
  t.characters[sim::testing::kBob].group = "";
  t.characters[sim::testing::kBob].known_places = {"Oak House"};
  t.groups[0].members = {"Ann"};
  return t;
}

bool Plans(const Agent& agent, const std::string& place, const std::string& hh_mm) {
  for (const Activity& a : agent.schedule()) {
    if (a.place == place && absl::FormatTime("%H:%M", a.start, absl::UTCTimeZone()) == hh_mm)
      return true;
  }
  return false;
}

class AgentTest : public CommunityTest {};

TEST_F(AgentTest, AHeardInvitationBecomesKnowledgeAScheduleEntryAndAWalkThere) {
  StartSimulator(PartyTown());
  AgentConfig ann_config = ConfigFor("Ann");
  ann_config.react_interval = absl::Hours(1);  // so the first talk is triggered by Bob in view
  Agent* ann = Join(ann_config);
  Agent* bob = Join(ConfigFor("Bob"));
  ASSERT_TRUE(ann && bob);
  EXPECT_FALSE(Plans(*bob, "Corner Market", "06:54"));

  RunAll(60);
  FlushAll();  // writes are sent behind the agents' steps
  EXPECT_GE(ann->stats().conversations, 1u);
  EXPECT_GE(bob->stats().conversations, 1u);
  // The invitation is in Bob's semantic memory, from the conversation's summary event.
  v1::HistoryRequest history;
  history.set_agent_id("Bob");
  history.set_subject("Club party");
  history.set_predicate("held_at");
  absl::StatusOr<v1::HistoryResponse> held = client_->History(history);
  ASSERT_TRUE(held.ok()) << held.status();
  ASSERT_EQ(held->items_size(), 1);
  EXPECT_EQ(held->items(0).object(), "Corner Market");
  EXPECT_EQ(held->items(0).source(), v1::KNOWLEDGE_SOURCE_CONVERSATION);
  EXPECT_NE(held->items(0).source_event_id(), 0u);
  // ... and in his schedule, with the place's location learned from what Ann said.
  EXPECT_TRUE(Plans(*bob, "Corner Market", "06:54"));

  RunAll(300);  // to 06:56
  EXPECT_EQ(bob->place(), "Corner Market");
  EXPECT_GT(bob->stats().path_plans, 0u);
}

TEST_F(AgentTest, ReactsEveryThetaReactWithNothingNew) {
  StartSimulator(PartyTown());
  AgentConfig config = ConfigFor("Bob");
  config.react_interval = absl::Seconds(60);
  Agent* bob = Join(config);  // alone: Ann is not joined and stands still out of its view
  ASSERT_TRUE(bob);
  RunAll(121);
  // Step 0 (nothing reacted to yet), then at 60 s and 120 s.
  EXPECT_EQ(bob->stats().reactions, 3u);
}

TEST_F(AgentTest, CarriesOnWhenTheMemoryServerRestarts) {
  StartSimulator(PartyTown());
  AgentConfig config = ConfigFor("Bob");
  config.goal_check_every = 5;
  config.give_up_after = absl::Milliseconds(300);
  Agent* bob = Join(config);
  ASSERT_TRUE(bob);
  RunAll(20);
  const std::string address = server_->address();
  client_.reset();
  server_.reset();  // down: the agent's writes wait
  ASSERT_TRUE(simulation_->SetCommunityGoal("Bob", "Water the plants at Oak House.").ok());
  RunAll(10);
  EXPECT_GT(bob->stats().pending_writes, 0u);
  Start(address);
  for (int i = 0; i < 200 && bob->stats().pending_writes > 0; ++i) RunAll(1);
  EXPECT_EQ(bob->stats().pending_writes, 0u);
  EXPECT_EQ(bob->character().community_goal, "Water the plants at Oak House.");

  // Everything it wrote is there: the events counted, the goal change among them.
  absl::StatusOr<v1::Agent> stored = client_->GetAgent("Bob");
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_EQ(stored->event_count(), bob->stats().events_written);
  v1::ListEventsRequest list;
  list.set_agent_id("Bob");
  absl::StatusOr<std::vector<v1::Event>> events = client_->ListEvents(list);
  ASSERT_TRUE(events.ok()) << events.status();
  bool goal_seen = false;
  for (const v1::Event& e : *events)
    goal_seen |= e.description() == "new community goal: Water the plants at Oak House.";
  EXPECT_TRUE(goal_seen);
}

TEST_F(AgentTest, WalksToABuildingAcrossATown) {
  sim::GeneratorConfig generate;
  generate.agents = 1;
  generate.groups = 1;
  generate.size_m = 200;
  generate.start_time = "2024-06-03T08:58:00";  // free time out of the house begins at 09:00
  absl::StatusOr<sim::Town> town = sim::GenerateTown(generate);
  ASSERT_TRUE(town.ok()) << town.status();
  StartSimulator(*town);
  Agent* agent = Join(ConfigFor(town->characters[0].name));
  ASSERT_TRUE(agent);
  RunAll(1);  // the first step plans the day
  // Where its schedule sends it at 09:00: the first place it knows that is not home.
  std::string goal;
  for (const Activity& a : agent->schedule()) {
    if (absl::FormatTime("%H:%M", a.start, absl::UTCTimeZone()) == "09:00") goal = a.place;
  }
  ASSERT_FALSE(goal.empty());
  ASSERT_NE(goal, town->characters[0].residence);
  for (int i = 0; i < 900 && agent->place() != goal; ++i) RunAll(1);
  EXPECT_EQ(agent->place(), goal);
}

TEST_F(AgentTest, BatchingFramesChangesTheCallsNotTheMap) {
  sim::GeneratorConfig generate;
  generate.agents = 1;
  generate.groups = 1;
  generate.size_m = 200;
  generate.start_time = "2024-06-03T08:59:00";  // it sets off for 09:00 within the first steps
  absl::StatusOr<sim::Town> town = sim::GenerateTown(generate);
  ASSERT_TRUE(town.ok()) << town.status();
  const std::string name = town->characters[0].name;
  // The same walk twice, a voxel call per frame and then one per 5 frames.
  std::vector<v1::ListPlacesResponse> maps;
  std::vector<uint64_t> voxel_calls;
  for (int batch : {1, 5}) {
    StartSimulator(*town);
    AgentConfig config = ConfigFor(name);
    config.voxel_batch_frames = batch;
    Agent* agent = Join(config);
    ASSERT_TRUE(agent);
    RunAll(93);  // not a multiple of 5: the last frames wait in the batch
    ASSERT_TRUE(agent->Flush().ok());
    EXPECT_GT(agent->stats().path_plans, 0u);
    voxel_calls.push_back(agent->stats().memory_calls.at("IntegrateVoxels"));
    v1::ListPlacesRequest list;
    list.set_agent_id(name);
    absl::StatusOr<v1::ListPlacesResponse> places = client_->ListPlaces(list);
    ASSERT_TRUE(places.ok()) << places.status();
    ASSERT_GE(places->places_size(), 1);
    maps.push_back(*places);
    agents_.clear();
    sim_server_->Shutdown();
    ASSERT_TRUE(client_->DeleteAgent(name).ok());
  }
  EXPECT_LT(voxel_calls[1] * 3, voxel_calls[0]);
  ASSERT_EQ(maps[1].places_size(), maps[0].places_size());
  for (int i = 0; i < maps[0].places_size(); ++i) {
    const v1::Place& once = maps[0].places(i);
    const v1::Place& batched = maps[1].places(i);
    SCOPED_TRACE(once.place());
    EXPECT_GT(once.voxels(), 0u);
    EXPECT_EQ(batched.place(), once.place());
    EXPECT_EQ(batched.blocks(), once.blocks());
    EXPECT_EQ(batched.voxels(), once.voxels());
    EXPECT_EQ(batched.known_cells(), once.known_cells());
    EXPECT_EQ(batched.free_cells(), once.free_cells());
    EXPECT_EQ(batched.obstacle_cells(), once.obstacle_cells());
  }
}

/// The party town with a Leadership Quest instead: Ann leads Club, whose members are Ann and
/// Bob, and must have tea and cake at Elm House by 07:40; both know Corner Market, which sells
/// them.
sim::Town QuestTown() {
  sim::Town t = PartyTown();
  t.characters[sim::testing::kAnn].community_goal =
      "You lead Club. By 07:40, buy 1 tea, 1 cake from the town's stores and bring them to Elm "
      "House. Only you know this list: ask your group's members to help.";
  t.characters[sim::testing::kBob].community_goal =
      "Help Ann, the leader of Club, with today's task.";
  t.characters[sim::testing::kBob].group = "Club";
  t.characters[sim::testing::kBob].known_places = {"Oak House", "Corner Market", "Elm House"};
  t.groups[0].members = {"Ann", "Bob"};
  return t;
}

TEST_F(AgentTest, ALeaderHandsOutAnErrandAndTheItemsAreBroughtToThePlace) {
  StartSimulator(QuestTown());
  Agent* ann = Join(ConfigFor("Ann"));
  Agent* bob = Join(ConfigFor("Bob"));
  ASSERT_TRUE(ann && bob);
  RunAll(450);
  const std::vector<std::string> delivered = simulation_->Read([](const sim::World& w) {
    std::vector<std::string> names;
    const int elm = w.town().FindPlace("Elm House");
    for (const sim::LyingItem& item : w.items()) {
      if (item.place == elm) names.push_back(item.name);
    }
    std::sort(names.begin(), names.end());
    return names;
  });
  EXPECT_EQ(delivered, (std::vector<std::string>{"cake", "tea"}));
  EXPECT_GE(bob->stats().conversations, 1u);
}

class MemoryModeTest : public CommunityTest, public ::testing::WithParamInterface<MemoryMode> {};

TEST_P(MemoryModeTest, RunsAShortDayEndToEnd) {
  StartSimulator(PartyTown());
  AgentConfig ann_config = ConfigFor("Ann"), bob_config = ConfigFor("Bob");
  ann_config.recall.mode = bob_config.recall.mode = GetParam();
  Agent* ann = Join(ann_config);
  Agent* bob = Join(bob_config);
  ASSERT_TRUE(ann && bob);
  RunAll(360);  // to 06:56
  EXPECT_EQ(bob->stats().steps, 360);
  EXPECT_GE(bob->stats().conversations, 1u);
  EXPECT_TRUE(Plans(*bob, "Corner Market", "06:54"));
  EXPECT_EQ(bob->place(), "Corner Market");

  FlushAll();
  absl::StatusOr<v1::Agent> stored = client_->GetAgent("Bob");
  ASSERT_TRUE(stored.ok()) << stored.status();
  v1::ListEventsRequest list;
  list.set_agent_id("Bob");
  absl::StatusOr<std::vector<v1::Event>> events = client_->ListEvents(list);
  ASSERT_TRUE(events.ok()) << events.status();
  switch (GetParam()) {
    case MemoryMode::kElla:
      EXPECT_GT(stored->event_count(), 0u);
      break;
    case MemoryMode::kGenerativeAgents:  // one text stream: no images, no places, importance
      ASSERT_FALSE(events->empty());
      for (const v1::Event& e : *events) {
        EXPECT_TRUE(e.image().empty());
        EXPECT_FALSE(e.has_location());
        EXPECT_TRUE(e.attributes().contains("importance")) << e.description();
      }
      break;
    case MemoryMode::kCoela:  // no long-term memory: nothing episodic on the server
      EXPECT_EQ(stored->event_count(), 0u);
      break;
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, MemoryModeTest,
                         ::testing::Values(MemoryMode::kElla, MemoryMode::kGenerativeAgents,
                                           MemoryMode::kCoela),
                         [](const ::testing::TestParamInfo<MemoryMode>& param) {
                           std::string name = MemoryModeName(param.param);
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

}  // namespace
}  // namespace ella::agent::testing
