#pragma once

// The agent's state between steps and the parts of one step (agent.cc: start and the step;
// agent_social.cc: reactions and conversations).
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conversation.h"
#include "day_plan.h"
#include "ella/agent/agent.h"
#include "ella/client/memory_client.h"
#include "memory_port.h"
#include "memory_writer.h"
#include "navigator.h"
#include "perception_step.h"
#include "recall.h"
#include "seed.h"
#include "sim_link.h"

namespace ella::agent {

/// Milliseconds since `start`, added to `*total`.
class StopWatch {
 public:
  explicit StopWatch(double* total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~StopWatch() {
    *total_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
                   .count();
  }

 private:
  double* total_;
  std::chrono::steady_clock::time_point start_;
};

class Agent::Impl {
 public:
  Impl(const AgentConfig& config, std::unique_ptr<Backbone> backbone,
       const std::atomic<bool>* stop);

  absl::Status Start();
  absl::StatusOr<bool> Step();

  // agent_social.cc
  /// Lines heard this step: replies in the conversation, or a conversation someone opens.
  std::optional<sim::v1::Action> Listen(absl::Time now, StepTiming& timing);
  /// The backbone's reaction, when something new arrived or θ_react has passed.
  std::optional<sim::v1::Action> MaybeReact(absl::Time now, bool news, const FramePerception& view,
                                            StepTiming& timing);
  /// Ends the conversation: the summary event, and its facts into semantic memory.
  void EndConversation(absl::Time now, StepTiming& timing);
  sim::v1::Action Say(const std::string& text);

  // agent.cc
  void PlanDay(absl::Time now, StepTiming& timing);
  void Replan(std::vector<Activity> activities, absl::Time now);
  std::optional<PlaceLocation> Locate(const std::string& place, absl::Time now);
  sim::v1::Action Navigate(absl::Time now);
  void CheckGoal(absl::Time now, StepTiming& timing);
  /// Queues events for AddEvents (counted as written).
  void WriteEvents(std::vector<v1::Event> events);
  /// An action event ("bought tea at Corner Market", "new community goal: ...").
  void RecordAction(const std::string& description, absl::Time now);
  /// The action event of the interaction the last step ended (bought, could not buy, put).
  void RecordInteraction(absl::Time now);
  void Perceive(absl::Time now, FramePerception* view, bool* news, StepTiming& timing);
  /// Adds a frame's voxels to the batch, sending the batch first if it is of another place and
  /// afterwards once it is full.
  void BatchVoxels(const std::string& place, const perception::VoxelDelta& delta);
  /// Sends the batched voxels (a queued write, like every other).
  void SendVoxels();
  std::vector<Activity> Remaining(absl::Time now) const;
  v1::Vec3 Position() const;

  AgentConfig config_;
  const std::atomic<bool>* stop_;
  std::unique_ptr<Backbone> backbone_;
  client::MemoryClient client_;
  MemoryPort memory_;
  SimLink sim_;
  Seed seed_;
  Character& character_ = seed_.character;
  std::unique_ptr<Recall> recall_;
  PerceptionStep perception_;
  std::unique_ptr<MemoryWriter> writer_;
  Navigator navigator_;
  std::map<std::string, PlaceLocation> places_;       ///< entrances the agent knows
  std::map<std::string, absl::Time> unknown_places_;  ///< asked memory, it did not know; when
  sim::v1::Observation observation_;
  /// Voxels of the frames not sent yet, all of one place.
  struct VoxelBatch {
    std::string place;
    perception::VoxelDelta voxels;
    int frames = 0;
  };
  VoxelBatch voxel_batch_;
  std::vector<PlannedActivity> day_;
  std::optional<absl::CivilDay> planned_day_;
  absl::Time last_reaction_ = absl::InfinitePast();
  std::optional<Conversation> conversation_;
  /// An interaction under way, written as an action event when its outcome is observed.
  struct Interaction {
    std::string action, target, place;
  };
  std::optional<Interaction> interaction_;
  std::map<std::string, absl::Time> last_talked_;  ///< partner -> when the last conversation ended
  AgentStats stats_;
  std::string last_decision_;  ///< logged when it changes
};

}  // namespace ella::agent
