// The simulated community: every character of the town as a capsule-bodied agent that walks,
// turns, enters and leaves places, buys, carries and drops items and speaks to those in earshot.
// One Step applies one action per agent and advances the clock by one step (1 s by default).
// Deterministic: the same town and actions give the same states.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "building_grid.h"
#include "town.h"

namespace ella::sim {

struct WorldConfig {
  double step_s = 1;                ///< simulated seconds per step (the paper: 1)
  double walk_speed_mps = 1;        ///< walking speed
  double body_radius_m = 0.3;       ///< capsule radius, for collisions and rendering
  double body_height_m = 1.7;       ///< capsule height
  double eye_height_m = 1.6;        ///< camera height above the ground
  double enter_radius_m = 5;        ///< a place is accessible within this of its entrance
  double pick_radius_m = 2;         ///< items lying outdoors within reach
  double speech_range_m = 10;       ///< converse range when the action gives none
  double max_speech_range_m = 50;   ///< the largest range an action may ask for
  size_t max_message_bytes = 2000;  ///< longest utterance
  double max_move_m = 100;          ///< longest move_forward
};

enum class ActionKind {
  kNone,
  kMoveForward,
  kTurnLeft,
  kTurnRight,
  kEnter,
  kExit,
  kPick,
  kPut,
  kConverse,
  kWait
};
enum class ActionStatus { kSuccess, kOngoing, kCollide, kFail };
const char* ActionStatusName(ActionStatus status);

struct Action {
  ActionKind kind = ActionKind::kNone;  ///< kNone continues a motion in progress, or waits
  double amount = 0;                    ///< metres (move, converse range) or degrees (turns)
  std::string text;                     ///< place (enter), item (pick), message (converse)
  int hand = 0;                         ///< 0 left, 1 right (pick, put)
};

inline Action MakeAction(ActionKind kind, double amount = 0) {
  Action a;
  a.kind = kind;
  a.amount = amount;
  return a;
}

// Checks an action's form (finite, in range, hand 0/1, message size); what the world makes of a
// well-formed action is its status.
absl::Status ValidateAction(const Action& action, const WorldConfig& config);

struct HeldItem {
  int64_t id = 0;  ///< 0: the hand is empty
  std::string name;
};

struct LyingItem {
  int64_t id = 0;
  std::string name;
  Vec2 position;
  int place = -1;  ///< -1 outdoors
};

struct SpeechEvent {
  int speaker = 0;
  std::string content;
  Vec2 position;
  int64_t step = 0;
  std::string time;  ///< ISO 8601 of that step
};

struct Agent {
  Vec2 position;
  double yaw_deg = 0;  ///< 0 along +x, counter-clockwise
  int place = -1;      ///< index into the town's places; -1 outdoors
  std::array<HeldItem, 2> hands;
  double cash = 0;
  double pending_forward_m = 0;  ///< of a move_forward still under way
  ActionStatus status = ActionStatus::kSuccess;
  std::string explanation;
  std::string community_goal;
  std::vector<SpeechEvent> heard;  ///< during the last step
};

struct WorldState;

// A converse action that reached someone; the log conversations are counted from.
struct Utterance {
  int64_t step = 0;
  int speaker = 0;
  std::vector<int> listeners;
  std::string content;
};

class World {
 public:
  World(Town town, const WorldConfig& config);

  void Reset();
  // The state at this step (world_state.h), and back to one: INVALID_ARGUMENT naming the field
  // when it does not fit this town, the world unchanged.
  WorldState State() const;
  absl::Status Restore(const WorldState& state);
  // actions[i] is agent i's (the town's character i); missing ones are kNone.
  void Step(const std::vector<Action>& actions);

  const Town& town() const { return town_; }
  const WorldConfig& config() const { return config_; }
  const BuildingGrid& buildings() const { return grid_; }
  const std::vector<Agent>& agents() const { return agents_; }
  const std::vector<LyingItem>& items() const { return items_; }
  const std::vector<Utterance>& utterances() const { return utterances_; }
  int64_t steps() const { return steps_; }
  absl::Time Now() const { return TimeAt(steps_); }
  absl::Time TimeAt(int64_t step) const;
  /// The town's start time, without the nights skipped since.
  absl::Time start_time() const { return start_; }
  static std::string FormatTime(absl::Time t);

  std::vector<int> AccessiblePlaces(int agent) const;
  // The building an agent is in, or whose footprint is nearest within the enter radius; -1.
  int CurrentBuilding(int agent) const;
  // Puts an agent outdoors at a free spot (scenario set-ups, tests); INVALID_ARGUMENT if a
  // building or the town's edge is in the way.
  absl::Status Teleport(int agent, Vec2 position, double yaw_deg);
  // Moves the clock forward to `t` (a night skipped); nothing if `t` is not later than now.
  void SkipClockTo(absl::Time t) {
    if (t > Now()) clock_skip_ += t - Now();
  }
  void SetCommunityGoal(int agent, std::string goal) {
    agents_[agent].community_goal = std::move(goal);
  }

 private:
  void Apply(int agent, const Action& action, std::vector<std::pair<int, Action>>& speech);
  void Move(Agent& agent, double distance);
  void Speak(int agent, const Action& action);
  bool Blocked(Vec2 p) const;
  Vec2 IndoorSpot(int agent, int place) const;
  void Fail(Agent& agent, std::string why);

  Town town_;
  WorldConfig config_;
  BuildingGrid grid_;
  absl::Time start_;
  absl::Duration clock_skip_ = absl::ZeroDuration();  ///< added by SkipClockTo
  std::vector<Agent> agents_;
  std::vector<LyingItem> items_;
  std::vector<std::vector<int>> stock_;  ///< per place, per store item
  std::vector<Utterance> utterances_;
  int64_t steps_ = 0;
  int64_t next_item_id_ = 1;
};

// Where a character starts: in front of its residence, facing away from the door.
Vec2 StartPosition(const Town& town, int character, double* yaw_deg);

}  // namespace ella::sim
