#pragma once

// Navigation (paper appendix): A* with PlanPath on the agent's own occupancy map to the
// entrance of the activity's place, the waypoints followed with turn and move_forward, a new
// plan after a collision, and `enter` at the entrance.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/memory/v1/spatial_memory.pb.h"
#include "ella/sim/v1/simulator.pb.h"
#include "seed.h"

namespace ella::agent {

namespace v1 = ::ella::memory::v1;

struct NavigatorConfig {
  double arrive_radius_m = 3;        ///< this close to the entrance, no walk is estimated
  double waypoint_radius_m = 0.7;    ///< a waypoint this close is reached
  double max_leg_m = 8;              ///< longest move_forward, so the agent looks around often
  double turn_tolerance_deg = 8;     ///< smaller heading errors are walked off
  double heuristic_weight = 5;       ///< PlanPath's weighted A* (1: exact)
  int min_steps_between_plans = 10;  ///< after a collision, plan again at most this often
  /// An agent that collides again and again near where it last planned waits twice as long
  /// before each further plan, up to this (plans over a whole town's window are the costly
  /// call); moving away resets the wait.
  int max_steps_between_plans = 160;
  double progress_m = 5;              ///< this far from the last plan's start counts as moving away
  double walk_speed_mps = 1;          ///< the simulator's walking speed, for commute estimates
  double detour_factor = 1.4;         ///< straight-line distance times this when no path is found
  int sidestep_after_collisions = 3;  ///< collisions in a row before stepping aside
};

/// PlanPath on the agent's map (the memory server's, with retries).
using PlanPathFn = std::function<absl::StatusOr<v1::PlanPathResponse>(const v1::PlanPathRequest&)>;

class Navigator {
 public:
  Navigator(std::string agent_id, PlanPathFn plan, const NavigatorConfig& config = {});

  /// Walk to `goal` and enter it; replaces any goal under way.
  void SetGoal(const PlaceLocation& goal);
  void Clear();
  const std::optional<PlaceLocation>& goal() const { return goal_; }
  /// Whether the agent is inside the goal's place.
  bool Arrived(const sim::v1::Observation& observation) const;

  /// The next action toward the goal after `observation`; an empty action continues a move
  /// under way. Only when there is a goal and the agent has not arrived.
  sim::v1::Action Next(const sim::v1::Observation& observation);

  /// Seconds to walk from (x, y) to `to`: the planned path's length at walking speed, or the
  /// straight line with a detour factor when the map has no path.
  double WalkSeconds(double x, double y, const PlaceLocation& to);

  int plans() const { return plans_; }

 private:
  void Plan(double x, double y);

  std::string agent_id_;
  PlanPathFn plan_;
  NavigatorConfig config_;
  std::optional<PlaceLocation> goal_;
  std::vector<v1::Vec3> path_;
  size_t next_ = 0;
  int collisions_ = 0;
  int plans_ = 0;
  int steps_since_plan_ = 0;
  int plan_wait_steps_ = 0;         ///< steps a collision waits for a new plan; 0: the minimum
  double plan_x_ = 0, plan_y_ = 0;  ///< where the last plan started
};

}  // namespace ella::agent
