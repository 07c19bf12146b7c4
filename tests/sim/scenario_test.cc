#include "scenario.h"

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "scripted_agent.h"
#include "town_generator.h"

namespace ella::sim {
namespace {

Town SmallTown() {
  GeneratorConfig config;
  config.seed = 3;
  config.size_m = 250;
  config.agents = 4;
  config.groups = 2;
  Town town = *GenerateTown(config);
  for (Character& c : town.characters) c.cash = 1000;
  return town;
}

ScriptStep Go(const std::string& place) { return {ScriptStep::kGoTo, place}; }
ScriptStep Enter(const std::string& place) { return {ScriptStep::kEnter, place}; }
ScriptStep Until(int64_t step) {
  ScriptStep s;
  s.kind = ScriptStep::kWaitUntil;
  s.step = step;
  return s;
}
ScriptStep Simple(ScriptStep::Kind kind, std::string text = "", int hand = 0) {
  ScriptStep s;
  s.kind = kind;
  s.text = std::move(text);
  s.hand = hand;
  return s;
}

// Runs scripted agents until the scenario ends; returns the monitor.
ScenarioMonitor RunScripted(World& world, const Scenario& scenario,
                            std::vector<std::vector<ScriptStep>> scripts) {
  ApplyScenarioGoals(scenario, world);
  ScenarioMonitor monitor(scenario, world);
  const WalkGrid grid(world.town(), WalkGrid::Config{});
  std::vector<ScriptedAgent> agents;
  for (size_t i = 0; i < scripts.size(); ++i)
    agents.emplace_back(static_cast<int>(i), scripts[i], &grid);
  while (!monitor.Finished(world)) {
    std::vector<Action> actions;
    for (ScriptedAgent& a : agents) actions.push_back(a.Next(world));
    world.Step(actions);
    monitor.AfterStep(world);
  }
  return monitor;
}

TEST(ScenarioTest, InfluenceBattleCountsAgentsAtThePartyAndOrganiserConversations) {
  World world(SmallTown(), WorldConfig{});
  const Town& town = world.town();
  // Members: group 0 = agents 0 and 2, group 1 = agents 1 and 3.
  ASSERT_EQ(town.characters[0].group, town.groups[0].name);
  Scenario s;
  s.kind = ScenarioKind::kInfluenceBattle;
  s.duration_s = 2400;
  const std::string party_place = town.groups[0].meeting_place;
  s.parties.push_back({town.groups[0].name, party_place, 1800, 600});
  ASSERT_TRUE(ValidateScenario(s, town).ok());
  ScenarioMonitor monitor =
      RunScripted(world, s,
                  {{Go(party_place), Enter(party_place), Until(1700),
                    Simple(ScriptStep::kSay, "welcome to " + party_place + "!")},
                   {Go(party_place), Enter(party_place), Until(1710),
                    Simple(ScriptStep::kSay, "thanks, nice party")},
                   {},
                   {}});
  EXPECT_NE(world.agents()[0].community_goal.find("hosts a party at " + party_place),
            std::string::npos);
  EXPECT_EQ(world.agents()[0].place, town.FindPlace(party_place));
  EXPECT_EQ(world.agents()[1].place, town.FindPlace(party_place));
  EXPECT_DOUBLE_EQ(monitor.ShowUpRate(world), 0.5);  // two of four agents
  EXPECT_EQ(monitor.ConversationCount(world), 1u);
  const nlohmann::json report = nlohmann::json::parse(monitor.ReportJson(world));
  EXPECT_EQ(report["scenario"], "influence_battle");
  EXPECT_EQ(report["show_up_rate"], 0.5);
  EXPECT_EQ(report["parties"][0]["present"].size(), 2u);
  EXPECT_EQ(report["conversations"]["count"], 1);
  EXPECT_TRUE(report["finished"]);
  EXPECT_EQ(report["steps"], 2400);
  // The organisers know from the start; agent 1 from the line naming the place it heard.
  const nlohmann::json& informed = report["parties"][0]["informed"];
  ASSERT_EQ(informed.size(), 3u) << informed.dump();
  EXPECT_EQ(informed[0]["elapsed_s"], 0.0);
  EXPECT_EQ(informed[1]["elapsed_s"], 0.0);
  EXPECT_EQ(informed[2]["agent"], town.characters[1].name);
  EXPECT_GE(informed[2]["elapsed_s"].get<double>(), 1700.0);
}

TEST(ScenarioTest, LeadershipQuestCountsItemsBroughtToTheGroupsPlace) {
  World world(SmallTown(), WorldConfig{});
  const Town& town = world.town();
  const Place* store = nullptr;
  for (const Place& p : town.places)
    if (p.type == PlaceType::kStores) store = store ? store : &p;
  ASSERT_NE(store, nullptr);
  const std::string home = town.groups[0].meeting_place;
  Scenario s;
  s.kind = ScenarioKind::kLeadershipQuest;
  s.duration_s = 10800;
  s.tasks.push_back(
      {town.groups[0].name,
       town.characters[0].name,
       home,
       {{store->items[0].name, 1}, {store->items[1].name, 1}, {store->items[2].name, 1}}});
  s.tasks.push_back({town.groups[1].name,
                     town.characters[1].name,
                     town.groups[1].meeting_place,
                     {{store->items[3].name, 2}}});
  ASSERT_TRUE(ValidateScenario(s, town).ok());
  ScenarioMonitor monitor = RunScripted(
      world, s,
      {{Go(store->name), Enter(store->name), Simple(ScriptStep::kPick, store->items[0].name, 0),
        Simple(ScriptStep::kPick, store->items[1].name, 1), Simple(ScriptStep::kExit), Go(home),
        Enter(home), Simple(ScriptStep::kPut, "", 0), Simple(ScriptStep::kPut, "", 1)},
       {},
       {},
       {}});
  EXPECT_NE(world.agents()[0].community_goal.find("bring them to " + home), std::string::npos);
  EXPECT_NE(world.agents()[2].community_goal.find("Help " + town.characters[0].name),
            std::string::npos);
  EXPECT_EQ(world.items().size(), 2u);
  EXPECT_NEAR(monitor.CompletionRate(world), (2.0 / 3 + 0) / 2, 1e-12);
  const nlohmann::json report = nlohmann::json::parse(monitor.ReportJson(world));
  EXPECT_EQ(report["groups"][0]["items"][0]["delivered"], 1);
  EXPECT_EQ(report["groups"][0]["items"][2]["delivered"], 0);
  EXPECT_EQ(report["conversations"]["count"], 0);
}

TEST(ScenarioTest, ScenarioFilesRoundTripAndBadOnesNameTheField) {
  const Town town = SmallTown();
  const Scenario battle = DefaultInfluenceBattle(town);
  ASSERT_EQ(battle.parties.size(), 2u);
  absl::StatusOr<Scenario> back = ScenarioFromJson(ScenarioToJson(battle), town);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ScenarioToJson(*back), ScenarioToJson(battle));
  const Scenario quest = DefaultLeadershipQuest(town);
  EXPECT_TRUE(ValidateScenario(quest, town).ok());
  EXPECT_EQ(quest.tasks.size(), 2u);

  Scenario bad = battle;
  bad.parties[0].place = "Atlantis";
  EXPECT_NE(ValidateScenario(bad, town).message().find("parties[0].place"), std::string::npos);
  bad = battle;
  bad.parties[0].start_s = 21000;
  EXPECT_FALSE(ValidateScenario(bad, town).ok());
  Scenario bad_quest = quest;
  bad_quest.tasks[0].leader = town.characters[1].name;  // not in group 0
  EXPECT_NE(ValidateScenario(bad_quest, town).message().find("tasks[0].leader"), std::string::npos);
  EXPECT_FALSE(ScenarioFromJson(R"({"kind": "tea_party"})", town).ok());
  EXPECT_FALSE(ScenarioFromJson("[]", town).ok());
}

}  // namespace
}  // namespace ella::sim
