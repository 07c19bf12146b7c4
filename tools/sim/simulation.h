// One running simulation as a service core: the world, its renderer, lockstep over joined
// agents, each agent's camera, and the evaluation monitor with its report. Transport-free; the
// gRPC service (sim_service.h) only translates to and from it.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "lockstep.h"
#include "renderer.h"
#include "scenario.h"
#include "world.h"
#include "world_state.h"

namespace ella::sim {

// What an agent gets after each step: ViCo's observation dictionary.
struct Observation {
  Frame frame;
  std::vector<SegmentLabel> labels;  ///< when segmentation is on
  Agent state;                       ///< pose, place, hands, cash, last action's status
  std::string place;                 ///< current place's name, "" outdoors
  std::string building;              ///< the building it is in or next to, ""
  std::vector<std::string> accessible_places;
  std::string time;
  int64_t steps = 0;
  std::vector<SpeechEvent> heard;  ///< since the agent's last observation
};

class Simulation {
 public:
  struct Config {
    WorldConfig world;
    Lockstep::Config lockstep;
    CameraConfig camera;               ///< defaults for what Join leaves unset
    std::optional<Scenario> scenario;  ///< an evaluation to run and score
    /// The step the evaluation begins at (0: from the start); the agents keep their state.
    int64_t scenario_start_step = 0;
    /// At that step the clock first skips to the next day at the town's start time (the
    /// paper's evaluations run on the morning after the first day).
    bool scenario_next_morning = false;
    std::string report_path;  ///< where the scenario's report goes when it ends
    /// Where the world begins (a saved first stage); none: the town's start. Reset goes back
    /// to it. One that does not fit the town leaves the world at the start: see status().
    std::optional<WorldState> initial_state;
  };

  Simulation(Town town, Config config);
  /// OK, or why the configured initial state could not be restored.
  const absl::Status& status() const { return status_; }
  /// The world now, as a file (world_state.h).
  absl::Status SaveState(const std::string& path) const;

  absl::StatusOr<Observation> Join(const std::string& agent, const CameraConfig& camera);
  absl::StatusOr<Observation> Step(const std::string& agent, const Action& action);
  absl::Status Leave(const std::string& agent);
  int64_t Reset();
  // Releases clients waiting in Step and refuses further steps: before a server shuts down.
  void Halt() { lockstep_->Halt(); }
  int PendingActions() const { return lockstep_->pending_actions(); }
  std::vector<bool> JoinedAgents() const { return lockstep_->JoinedAgents(); }

  absl::StatusOr<Character> GetCharacter(const std::string& agent) const;
  absl::StatusOr<Character> SetCommunityGoal(const std::string& agent, const std::string& goal);
  std::string TownJson() const;
  std::string ReportJson() const;  ///< "" without a scenario
  // When a scenario runs that has not finished and a report path is set: writes the report so
  // far, marked partial (the server is stopping). Returns whether it wrote one.
  absl::StatusOr<bool> WritePartialReport() const;
  bool ScenarioFinished() const;
  const Config& config() const { return config_; }

  template <typename F>
  auto Read(F fn) const {
    return lockstep_->Read(fn);
  }

 private:
  absl::StatusOr<int> AgentIndex(const std::string& agent) const;
  Observation Observe(int agent);
  bool AfterStep(World& world);
  // Starts the scenario now: the clock skips to the next morning if asked, goals, monitor.
  void BeginScenario(World& world);
  Character CharacterNow(const World& world, int agent) const;

  /// Back to the configured initial state, if any.
  void RestoreInitialState(World& world);

  Config config_;
  absl::Status status_;
  World world_;
  Renderer renderer_;
  std::unique_ptr<Lockstep> lockstep_;
  std::unique_ptr<ScenarioMonitor> monitor_;
  std::vector<CameraConfig> cameras_;
  std::mutex cameras_mu_;
};

}  // namespace ella::sim
