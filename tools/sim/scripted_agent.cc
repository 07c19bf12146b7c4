#include "scripted_agent.h"

#include <cmath>

namespace ella::sim {

ScriptedAgent::ScriptedAgent(int agent, std::vector<ScriptStep> script, const WalkGrid* grid)
    : agent_(agent), script_(std::move(script)), grid_(grid) {}

Action ScriptedAgent::Walk(const World& world, Vec2 goal) {
  const Agent& me = world.agents()[agent_];
  if (path_.empty() || me.status == ActionStatus::kCollide) {
    path_ = grid_->Path(me.position, goal);
    waypoint_ = 1;
    if (path_.empty()) return MakeAction(ActionKind::kWait);
  }
  while (waypoint_ < path_.size() && Distance(path_[waypoint_], me.position) < 0.05) ++waypoint_;
  if (waypoint_ >= path_.size()) return MakeAction(ActionKind::kWait);
  const Vec2 to = path_[waypoint_] - me.position;
  double turn = std::atan2(to.y, to.x) * 180 / kPi - me.yaw_deg;
  turn = std::remainder(turn, 360.0);
  if (std::fabs(turn) > 0.5)
    return MakeAction(turn > 0 ? ActionKind::kTurnLeft : ActionKind::kTurnRight, std::fabs(turn));
  return MakeAction(ActionKind::kMoveForward,
                    std::min(std::hypot(to.x, to.y), world.config().walk_speed_mps));
}

Action ScriptedAgent::Next(const World& world) {
  const Agent& me = world.agents()[agent_];
  while (next_ < script_.size()) {
    const ScriptStep& step = script_[next_];
    switch (step.kind) {
      case ScriptStep::kGoTo: {
        const int place = world.town().FindPlace(step.text);
        if (place < 0 || me.place >= 0) break;  // nothing to walk to, or indoors: skip
        const Vec2 door = world.town().buildings[world.town().places[place].building].entrance;
        if (Distance(door, me.position) <= 1.0) break;
        return Walk(world, door);
      }
      case ScriptStep::kWaitUntil:
        if (world.steps() < step.step) return MakeAction(ActionKind::kWait);
        break;
      default: {
        if (acted_) {
          acted_ = false;
          break;
        }
        acted_ = true;
        Action a;
        a.kind = step.kind == ScriptStep::kEnter  ? ActionKind::kEnter
                 : step.kind == ScriptStep::kExit ? ActionKind::kExit
                 : step.kind == ScriptStep::kSay  ? ActionKind::kConverse
                 : step.kind == ScriptStep::kPick ? ActionKind::kPick
                                                  : ActionKind::kPut;
        a.text = step.text;
        a.hand = step.hand;
        a.amount = step.range_m;
        return a;
      }
    }
    ++next_;
    path_.clear();
  }
  return MakeAction(ActionKind::kWait);
}

Action Wanderer::Next(ActionStatus last) {
  if (last == ActionStatus::kCollide || rng_.Uniform() < 0.02)
    return MakeAction(ActionKind::kTurnLeft, rng_.Uniform(60, 300));
  return MakeAction(ActionKind::kMoveForward, 1.0);
}

}  // namespace ella::sim
