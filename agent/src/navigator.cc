#include "navigator.h"

#include <cmath>

namespace ella::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Degrees in (-180, 180].
double Wrap(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg <= -180) deg += 360;
  if (deg > 180) deg -= 360;
  return deg;
}

v1::Vec3 Point(double x, double y) {
  v1::Vec3 p;
  p.set_x(x);
  p.set_y(y);
  return p;
}

v1::Rect PointRect(double x, double y) {
  v1::Rect r;
  r.set_min_x(x);
  r.set_min_y(y);
  r.set_max_x(x);
  r.set_max_y(y);
  return r;
}

sim::v1::Action Turn(double deg) {
  sim::v1::Action a;
  if (deg > 0) {
    a.mutable_turn_left()->set_degrees(deg);
  } else {
    a.mutable_turn_right()->set_degrees(-deg);
  }
  return a;
}

sim::v1::Action Forward(double m) {
  sim::v1::Action a;
  a.mutable_move_forward()->set_distance_m(m);
  return a;
}

}  // namespace

Navigator::Navigator(std::string agent_id, PlanPathFn plan, const NavigatorConfig& config)
    : agent_id_(std::move(agent_id)), plan_(std::move(plan)), config_(config) {}

void Navigator::SetGoal(const PlaceLocation& goal) {
  if (goal_ && goal_->name == goal.name) return;
  goal_ = goal;
  path_.clear();
  next_ = 0;
  collisions_ = 0;
  plan_wait_steps_ = 0;
}

void Navigator::Clear() {
  goal_.reset();
  path_.clear();
  next_ = 0;
}

bool Navigator::Arrived(const sim::v1::Observation& o) const {
  return goal_ && o.current_place() == goal_->name;
}

void Navigator::Plan(double x, double y) {
  ++plans_;
  steps_since_plan_ = 0;
  plan_x_ = x, plan_y_ = y;
  v1::PlanPathRequest request;
  request.set_agent_id(agent_id_);
  *request.mutable_start() = Point(x, y);
  *request.mutable_goal() = PointRect(goal_->x, goal_->y);
  for (size_t i = next_; i < path_.size(); ++i) *request.add_previous_path() = path_[i];
  request.set_heuristic_weight(config_.heuristic_weight);
  absl::StatusOr<v1::PlanPathResponse> planned = plan_(request);
  path_.clear();
  next_ = 0;
  if (planned.ok() && planned->found()) {
    path_.assign(planned->waypoints().begin(), planned->waypoints().end());
  } else {
    path_.push_back(Point(goal_->x, goal_->y));  // nothing known yet: head straight there
  }
}

sim::v1::Action Navigator::Next(const sim::v1::Observation& o) {
  if (!goal_ || Arrived(o)) return {};
  if (!o.current_place().empty()) {  // leave the place we are in first
    sim::v1::Action exit;
    exit.mutable_exit();
    return exit;
  }
  const sim::v1::ActionStatus last = o.action_status();
  ++steps_since_plan_;
  if (last == sim::v1::ONGOING) return {};  // a move under way: let it finish
  const double x = o.pose().position().x(), y = o.pose().position().y();
  const bool accessible = std::find(o.accessible_places().begin(), o.accessible_places().end(),
                                    goal_->name) != o.accessible_places().end();
  if (accessible) {
    sim::v1::Action enter;
    enter.mutable_enter()->set_place(goal_->name);
    return enter;
  }
  if (last == sim::v1::COLLIDE) {
    ++collisions_;
    if (collisions_ % config_.sidestep_after_collisions == 0) {
      path_.clear();
      return Turn(collisions_ % 2 == 0 ? 60 : -60);  // then the next plan starts elsewhere
    }
    if (std::hypot(x - plan_x_, y - plan_y_) > config_.progress_m) plan_wait_steps_ = 0;
    if (steps_since_plan_ < std::max(plan_wait_steps_, config_.min_steps_between_plans)) {
      return Turn(collisions_ % 2 == 0 ? 30 : -30);  // just planned: try around the obstacle
    }
    plan_wait_steps_ = std::min(2 * std::max(plan_wait_steps_, config_.min_steps_between_plans),
                                config_.max_steps_between_plans);
    Plan(x, y);
  } else if (last == sim::v1::SUCCESS) {
    collisions_ = 0;
  }
  if (path_.empty() || next_ >= path_.size()) Plan(x, y);
  while (next_ + 1 < path_.size() &&
         std::hypot(path_[next_].x() - x, path_[next_].y() - y) < config_.waypoint_radius_m) {
    ++next_;
  }
  const v1::Vec3& w = path_[next_];
  const double dist = std::hypot(w.x() - x, w.y() - y);
  if (dist < config_.waypoint_radius_m) {  // at the path's end but not accessible: go closer
    return Forward(std::min(1.0, std::hypot(goal_->x - x, goal_->y - y) + 0.1));
  }
  const double heading = std::atan2(w.y() - y, w.x() - x) * 180 / kPi;
  const double turn = Wrap(heading - o.pose().yaw_deg());
  if (std::fabs(turn) > config_.turn_tolerance_deg) return Turn(turn);
  return Forward(std::min(dist, config_.max_leg_m));
}

double Navigator::WalkSeconds(double x, double y, const PlaceLocation& to) {
  const double straight = std::hypot(to.x - x, to.y - y);
  if (straight < config_.arrive_radius_m) return 0;
  v1::PlanPathRequest request;
  request.set_agent_id(agent_id_);
  *request.mutable_start() = Point(x, y);
  *request.mutable_goal() = PointRect(to.x, to.y);
  request.set_heuristic_weight(config_.heuristic_weight);
  absl::StatusOr<v1::PlanPathResponse> planned = plan_(request);
  const double metres =
      planned.ok() && planned->found() ? planned->length_m() : straight * config_.detour_factor;
  return metres / config_.walk_speed_mps;
}

}  // namespace ella::agent
