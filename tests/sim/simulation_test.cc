#include "simulation.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "runner.h"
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
  EXPECT_FALSE(parsed["partial"]);
  // Stopping the server now keeps the finished report.
  EXPECT_FALSE(*simulation.WritePartialReport());
  std::filesystem::remove(report);
  EXPECT_EQ(simulation.Reset(), 0);  // a reset starts the evaluation again
  EXPECT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
}

TEST(SimulationTest, AnEvaluationBeginsTheNextMorningWithTheAgentsAsTheyAre) {
  const Town town = Generated(5);
  Scenario scenario = DefaultInfluenceBattle(town);
  scenario.duration_s = 20;
  Simulation::Config config;
  config.scenario = scenario;
  config.scenario_start_step = 10;
  config.scenario_next_morning = true;
  config.camera.rgb = config.camera.depth = config.camera.segmentation = false;
  Simulation simulation(town, config);
  const std::string& name = town.characters[0].name;
  const std::string first_goal = town.characters[0].community_goal;
  EXPECT_EQ(simulation.GetCharacter(name)->community_goal, first_goal);
  ASSERT_TRUE(simulation.Join(name, config.camera).ok());
  Observation obs;
  for (int i = 0; i < 9; ++i) {
    obs = *simulation.Step(name, MakeAction(ActionKind::kMoveForward, 1));
  }
  EXPECT_EQ(obs.time, "2024-06-03T08:00:09");
  EXPECT_EQ(simulation.GetCharacter(name)->community_goal, first_goal);
  EXPECT_FALSE(simulation.ScenarioFinished());
  const double x_before = obs.state.position.x, y_before = obs.state.position.y;

  obs = *simulation.Step(name, MakeAction(ActionKind::kWait));  // step 10: the evaluation begins
  EXPECT_EQ(obs.time, "2024-06-04T08:00:00");                   // the next morning
  EXPECT_EQ(obs.state.position.x, x_before);                    // where it was
  EXPECT_EQ(obs.state.position.y, y_before);
  EXPECT_NE(simulation.GetCharacter(name)->community_goal.find("hosts a party"), std::string::npos);
  EXPECT_NE(simulation.GetCharacter(name)->community_goal.find("from 13:30 to 14:00"),
            std::string::npos);  // 5.5 h after the evaluation's start, not the town's
  for (int i = 0; i < 19; ++i)
    ASSERT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
  EXPECT_FALSE(simulation.ScenarioFinished());
  ASSERT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
  EXPECT_TRUE(simulation.ScenarioFinished());  // 20 s after it began
  const nlohmann::json report = nlohmann::json::parse(simulation.ReportJson());
  EXPECT_EQ(report["start_step"], 10);
  EXPECT_EQ(report["start_time"], "2024-06-04T08:00:00");
  // Party times count from the evaluation's start, on its day.
  for (const nlohmann::json& party : report["parties"]) {
    EXPECT_EQ(party["start"].get<std::string>().substr(0, 10), "2024-06-04") << party.dump();
  }
}

TEST(SimulationTest, StoppingBeforeTheEvaluationEndsWritesAPartialReport) {
  const Town town = Generated(5);
  const std::string report = (std::filesystem::temp_directory_path() /
                              ("ella-sim-partial-" + std::to_string(::getpid()) + ".json"))
                                 .string();
  Simulation::Config config;
  config.scenario = DefaultInfluenceBattle(town);
  config.report_path = report;
  config.camera.rgb = config.camera.depth = config.camera.segmentation = false;
  Simulation simulation(town, config);
  const std::string& name = town.characters[0].name;
  ASSERT_TRUE(simulation.Join(name, config.camera).ok());
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(simulation.Step(name, MakeAction(ActionKind::kWait)).ok());
  ASSERT_TRUE(*simulation.WritePartialReport());
  std::ifstream in(report);
  ASSERT_TRUE(in.good());
  const nlohmann::json parsed = nlohmann::json::parse(in);
  EXPECT_TRUE(parsed["partial"]);
  EXPECT_FALSE(parsed["finished"]);
  EXPECT_EQ(parsed["steps"], 5);
  std::filesystem::remove(report);
}

TEST(SimulationTest, AStoppedRunEndsAtAStepWithWholeLinesAndAPartialReport) {
  const Town town = Generated(5);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ella-sim-run-" + std::to_string(::getpid()));
  RunConfig config;
  config.steps = 50;
  config.camera.width = config.camera.height = 16;
  config.frames_dir = (dir / "frames").string();
  config.frame_every = 1;
  config.trajectories_csv = (dir / "t.csv").string();
  config.trajectory_every = 1;
  config.scenario = DefaultInfluenceBattle(town);
  config.report_path = (dir / "report.json").string();
  std::filesystem::create_directories(dir);
  const std::atomic<bool> stop{true};  // as if SIGINT came before the first step
  config.stop = &stop;
  absl::StatusOr<RunResult> stopped = RunInProcess(town, config);
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_TRUE(stopped->stopped);
  EXPECT_EQ(stopped->steps, 0);
  std::ifstream in(config.report_path);
  const nlohmann::json parsed = nlohmann::json::parse(in);
  EXPECT_TRUE(parsed["partial"]);

  const std::atomic<bool> go{false};
  config.stop = &go;
  config.steps = 2;
  ASSERT_TRUE(RunInProcess(town, config).ok());
  std::ifstream csv(config.trajectories_csv);
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) {
    ++lines;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 4) << line;
  }
  EXPECT_EQ(lines, 1 + 2 * static_cast<int>(town.characters.size()));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(config.frames_dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename().string().find(' '), std::string::npos) << entry.path();
  }
  // RGB, depth and pose per agent and step.
  EXPECT_EQ(files, 3 * 2 * static_cast<int>(town.characters.size()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ella::sim
