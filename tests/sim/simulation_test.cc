#include "simulation.h"

#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "scripted_agent.h"
#include "town_generator.h"

namespace ella::sim {
namespace {

Town Generated(uint64_t seed) {
  GeneratorConfig g;
  g.seed = seed;
  g.agents = 3;
  g.groups = 1;
  g.size_m = 250;
  return *GenerateTown(g);
}

// Joins one agent (so every Step advances at once) and steps it with a wanderer's actions.
std::vector<Observation> Play(const Town& town, int steps) {
  Simulation::Config config;
  config.camera.width = 40;
  config.camera.height = 30;
  Simulation simulation(town, config);
  std::vector<Observation> seen;
  seen.push_back(*simulation.Join(town.characters[0].name, config.camera));
  Wanderer wanderer(42);
  for (int i = 0; i < steps; ++i)
    seen.push_back(
        *simulation.Step(town.characters[0].name, wanderer.Next(seen.back().state.status)));
  return seen;
}

TEST(SimulationTest, SameTownSeedAndActionsGiveIdenticalObservations) {
  const std::vector<Observation> a = Play(Generated(5), 60), b = Play(Generated(5), 60);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame.rgb, b[i].frame.rgb) << i;
    EXPECT_EQ(a[i].frame.depth, b[i].frame.depth) << i;
    EXPECT_EQ(a[i].frame.segmentation, b[i].frame.segmentation) << i;
    EXPECT_EQ(a[i].frame.extrinsics, b[i].frame.extrinsics) << i;
    EXPECT_EQ(a[i].state.position.x, b[i].state.position.x) << i;
    EXPECT_EQ(a[i].time, b[i].time) << i;
  }
  EXPECT_EQ(a.back().steps, 60);
  // And the views do change as the agent walks: not a frozen frame.
  EXPECT_NE(a.front().frame.rgb, a.back().frame.rgb);
  const std::vector<Observation> other = Play(Generated(6), 60);
  EXPECT_NE(other.front().frame.rgb, a.front().frame.rgb);
}

TEST(SimulationTest, AFinishedEvaluationWritesItsReportAndStopsTheWorld) {
  const Town town = Generated(5);
  Scenario scenario = DefaultInfluenceBattle(town);
  scenario.duration_s = 30;
  scenario.parties[0].start_s = 10;
  scenario.parties[0].duration_s = 10;
  const std::string report = (std::filesystem::temp_directory_path() /
                              ("ella-sim-report-" + std::to_string(::getpid()) + ".json"))
                                 .string();
  Simulation::Config config;
  config.scenario = scenario;
  config.report_path = report;
  config.camera.rgb = config.camera.depth = config.camera.segmentation = false;
  Simulation simulation(town, config);
  const std::string& name = town.characters[0].name;
  EXPECT_NE(simulation.GetCharacter(name)->community_goal.find("hosts a party"), std::string::npos);
  ASSERT_TRUE(simulation.Join(name, config.camera).ok());
  for (int i = 0; i < 30; ++i)
    ASSERT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
  EXPECT_TRUE(simulation.ScenarioFinished());
  const absl::StatusOr<Observation> after = simulation.Step(name, MakeAction(ActionKind::kWait));
  EXPECT_EQ(after.status().code(), absl::StatusCode::kFailedPrecondition);
  std::ifstream in(report);
  ASSERT_TRUE(in.good());
  const nlohmann::json parsed = nlohmann::json::parse(in);
  EXPECT_EQ(parsed["scenario"], "influence_battle");
  EXPECT_EQ(parsed["show_up_rate"], 0.0);
  EXPECT_TRUE(parsed["finished"]);
  std::filesystem::remove(report);
  EXPECT_EQ(simulation.Reset(), 0);  // a reset starts the evaluation again
  EXPECT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
}

}  // namespace
}  // namespace ella::sim
