#include "world.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "ella/base/status_macros.h"
#include "world_state.h"

namespace ella::sim {
namespace {

double NormaliseDegrees(double d) {
  d = std::fmod(d, 360.0);
  return d < 0 ? d + 360.0 : d;
}

// Unit vector from the footprint's nearest point towards p (outward, at an entrance).
Vec2 Outward(const Rect& r, Vec2 p) {
  const Vec2 nearest{std::clamp(p.x, r.min.x, r.max.x), std::clamp(p.y, r.min.y, r.max.y)};
  const Vec2 d = p - nearest;
  const double len = std::hypot(d.x, d.y);
  return len > 0 ? d * (1 / len) : Vec2{1, 0};
}

}  // namespace

const char* ActionStatusName(ActionStatus status) {
  switch (status) {
    case ActionStatus::kSuccess:
      return "SUCCESS";
    case ActionStatus::kOngoing:
      return "ONGOING";
    case ActionStatus::kCollide:
      return "COLLIDE";
    case ActionStatus::kFail:
    default:
      return "FAIL";
  }
}

absl::Status ValidateAction(const Action& action, const WorldConfig& config) {
  auto bad = [](auto... parts) { return absl::InvalidArgumentError(absl::StrCat(parts...)); };
  switch (action.kind) {
    case ActionKind::kMoveForward:
      if (!(action.amount > 0 && action.amount <= config.max_move_m))
        return bad("action.move_forward.distance_m: expected (0, ", config.max_move_m, "]");
      break;
    case ActionKind::kTurnLeft:
    case ActionKind::kTurnRight:
      if (!(action.amount > 0 && action.amount <= 360))
        return bad("action.turn.degrees: expected (0, 360]");
      break;
    case ActionKind::kEnter:
      if (action.text.empty() || action.text.size() > 200)
        return bad("action.enter.place: expected a place name");
      break;
    case ActionKind::kPick:
      if (action.text.empty() || action.text.size() > 200)
        return bad("action.pick.item: expected an item name");
      [[fallthrough]];
    case ActionKind::kPut:
      if (action.hand != 0 && action.hand != 1) return bad("action.hand: expected 0 or 1");
      break;
    case ActionKind::kConverse:
      if (action.text.empty() || action.text.size() > config.max_message_bytes)
        return bad("action.converse.message: expected 1..", config.max_message_bytes, " bytes");
      if (!(action.amount >= 0 && action.amount <= config.max_speech_range_m))
        return bad("action.converse.range_m: expected [0, ", config.max_speech_range_m, "]");
      break;
    default:
      break;
  }
  return absl::OkStatus();
}

Vec2 StartPosition(const Town& town, int character, double* yaw_deg) {
  const Place& home = town.places[town.FindPlace(town.characters[character].residence)];
  const Building& b = town.buildings[home.building];
  const Vec2 out = Outward(b.footprint, b.entrance);
  // Housemates stand side by side, not on top of each other.
  const Vec2 side{-out.y, out.x};
  if (yaw_deg) *yaw_deg = NormaliseDegrees(std::atan2(out.y, out.x) * 180 / kPi);
  return b.entrance + side * ((character % 3) - 1) * 0.8;
}

World::World(Town town, const WorldConfig& config)
    : town_(std::move(town)), config_(config), grid_(town_.buildings, town_.size_m, 8.0) {
  std::string error;
  if (!absl::ParseTime("%Y-%m-%dT%H:%M:%S", town_.start_time, absl::UTCTimeZone(), &start_, &error))
    start_ = absl::FromUnixSeconds(0);
  Reset();
}

void World::Reset() {
  agents_.assign(town_.characters.size(), Agent{});
  for (size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    a.position = StartPosition(town_, static_cast<int>(i), &a.yaw_deg);
    a.cash = town_.characters[i].cash;
    a.community_goal = town_.characters[i].community_goal;
  }
  stock_.clear();
  for (const Place& p : town_.places) {
    std::vector<int> stock;
    for (const StoreItem& item : p.items) stock.push_back(item.stock);
    stock_.push_back(stock);
  }
  items_.clear();
  utterances_.clear();
  steps_ = 0;
  clock_skip_ = absl::ZeroDuration();
  next_item_id_ = 1;
}

WorldState World::State() const {
  WorldState s{steps_, clock_skip_, next_item_id_, agents_, items_, stock_, utterances_};
  for (Agent& a : s.agents) a.heard.clear();
  return s;
}

absl::Status World::Restore(const WorldState& state) {
  RETURN_IF_ERROR(ValidateWorldState(state, town_));
  steps_ = state.steps;
  clock_skip_ = state.clock_skip;
  next_item_id_ = state.next_item_id;
  agents_ = state.agents;
  items_ = state.items;
  stock_ = state.stock;
  utterances_ = state.utterances;
  return absl::OkStatus();
}

absl::Time World::TimeAt(int64_t step) const {
  return start_ + clock_skip_ + absl::Milliseconds(std::llround(step * config_.step_s * 1000));
}

std::string World::FormatTime(absl::Time t) {
  return absl::FormatTime("%Y-%m-%dT%H:%M:%S", t, absl::UTCTimeZone());
}

absl::Status World::Teleport(int agent, Vec2 position, double yaw_deg) {
  if (agent < 0 || agent >= static_cast<int>(agents_.size()))
    return absl::InvalidArgumentError("agent: no such agent");
  if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(yaw_deg) ||
      Blocked(position))
    return absl::InvalidArgumentError("position: not a free spot in the town");
  Agent& a = agents_[agent];
  a.position = position;
  a.yaw_deg = NormaliseDegrees(yaw_deg);
  a.place = -1;
  a.pending_forward_m = 0;
  return absl::OkStatus();
}

bool World::Blocked(Vec2 p) const {
  const double r = config_.body_radius_m;
  if (p.x < r || p.y < r || p.x > town_.size_m - r || p.y > town_.size_m - r) return true;
  bool blocked = false;
  grid_.ForEachNear(
      p, r, [&](int b) { blocked = blocked || town_.buildings[b].footprint.DistanceTo(p) < r; });
  return blocked;
}

std::vector<int> World::AccessiblePlaces(int agent) const {
  std::vector<int> out;
  const Agent& a = agents_[agent];
  if (a.place >= 0) return out;
  grid_.ForEachNear(a.position, config_.enter_radius_m + grid_.cell_m(), [&](int b) {
    const Building& building = town_.buildings[b];
    if (building.place >= 0 && Distance(building.entrance, a.position) <= config_.enter_radius_m &&
        std::find(out.begin(), out.end(), building.place) == out.end())
      out.push_back(building.place);
  });
  std::sort(out.begin(), out.end());
  return out;
}

int World::CurrentBuilding(int agent) const {
  const Agent& a = agents_[agent];
  if (a.place >= 0) return town_.places[a.place].building;
  int best = -1;
  double best_distance = config_.enter_radius_m;
  grid_.ForEachNear(a.position, config_.enter_radius_m, [&](int b) {
    const double d = town_.buildings[b].footprint.DistanceTo(a.position);
    if (d < best_distance || (d == best_distance && b < best)) best_distance = d, best = b;
  });
  return best;
}

Vec2 World::IndoorSpot(int agent, int place) const {
  const Building& b = town_.buildings[town_.places[place].building];
  const Vec2 out = Outward(b.footprint, b.entrance);
  const Vec2 side{-out.y, out.x};
  const Rect inner = b.footprint.Inflated(-0.6);
  Vec2 p = b.entrance - out * 3.0 + side * (((agent % 5) - 2) * 0.9);
  p.x = std::clamp(p.x, std::min(inner.min.x, inner.max.x), std::max(inner.min.x, inner.max.x));
  p.y = std::clamp(p.y, std::min(inner.min.y, inner.max.y), std::max(inner.min.y, inner.max.y));
  return p;
}

void World::Fail(Agent& agent, std::string why) {
  agent.status = ActionStatus::kFail;
  agent.explanation = std::move(why);
}

void World::Move(Agent& agent, double distance) {
  const double yaw = Radians(agent.yaw_deg);
  const Vec2 dir{std::cos(yaw), std::sin(yaw)};
  constexpr double kSubstepM = 0.05;  // finer than any wall an agent could step through
  double moved = 0;
  while (moved < distance - 1e-9) {
    const double step = std::min(kSubstepM, distance - moved);
    const Vec2 next = agent.position + dir * step;
    if (Blocked(next)) {
      agent.status = ActionStatus::kCollide;
      agent.explanation =
          absl::StrFormat("stopped after %.2f m by a building or the town's edge", moved);
      agent.pending_forward_m = 0;
      return;
    }
    agent.position = next;
    moved += step;
  }
  agent.pending_forward_m -= distance;
  if (agent.pending_forward_m > 1e-9) {
    agent.status = ActionStatus::kOngoing;
    agent.explanation = absl::StrFormat("%.2f m still to go", agent.pending_forward_m);
  } else {
    agent.pending_forward_m = 0;
    agent.status = ActionStatus::kSuccess;
    agent.explanation.clear();
  }
}

void World::Apply(int index, const Action& action, std::vector<std::pair<int, Action>>& speech) {
  Agent& agent = agents_[index];
  if (absl::Status s = ValidateAction(action, config_); !s.ok()) {
    agent.pending_forward_m = 0;
    return Fail(agent, std::string(s.message()));
  }
  // Any new action but "none" cancels a motion under way.
  if (action.kind != ActionKind::kNone) agent.pending_forward_m = 0;
  agent.status = ActionStatus::kSuccess;
  agent.explanation.clear();
  const double reach = config_.walk_speed_mps * config_.step_s;
  switch (action.kind) {
    case ActionKind::kNone:
      if (agent.pending_forward_m > 0) Move(agent, std::min(reach, agent.pending_forward_m));
      return;
    case ActionKind::kWait:
      return;
    case ActionKind::kMoveForward:
      if (agent.place >= 0)
        return Fail(agent, "inside " + town_.places[agent.place].name + ": exit first");
      agent.pending_forward_m = action.amount;
      return Move(agent, std::min(reach, action.amount));
    case ActionKind::kTurnLeft:
      agent.yaw_deg = NormaliseDegrees(agent.yaw_deg + action.amount);
      return;
    case ActionKind::kTurnRight:
      agent.yaw_deg = NormaliseDegrees(agent.yaw_deg - action.amount);
      return;
    case ActionKind::kEnter: {
      if (agent.place >= 0) return Fail(agent, "already inside " + town_.places[agent.place].name);
      const int place = town_.FindPlace(action.text);
      if (place < 0) return Fail(agent, "no place named " + action.text);
      const std::vector<int> near = AccessiblePlaces(index);
      if (std::find(near.begin(), near.end(), place) == near.end())
        return Fail(agent,
                    absl::StrFormat("%s is not accessible: its entrance is %.1f m away "
                                    "(at most %.1f m)",
                                    action.text,
                                    Distance(town_.buildings[town_.places[place].building].entrance,
                                             agent.position),
                                    config_.enter_radius_m));
      agent.place = place;
      agent.position = IndoorSpot(index, place);
      return;
    }
    case ActionKind::kExit: {
      if (agent.place < 0) return Fail(agent, "not inside a place");
      const Building& b = town_.buildings[town_.places[agent.place].building];
      const Vec2 out = Outward(b.footprint, b.entrance);
      agent.place = -1;
      agent.position = b.entrance;
      agent.yaw_deg = NormaliseDegrees(std::atan2(out.y, out.x) * 180 / kPi);
      return;
    }
    case ActionKind::kPick: {
      HeldItem& hand = agent.hands[action.hand];
      if (hand.id != 0)
        return Fail(agent, absl::StrCat("hand ", action.hand, " holds ", hand.name));
      // Items lying within reach first (free), then the store's shelves (bought).
      for (size_t i = 0; i < items_.size(); ++i) {
        const LyingItem& item = items_[i];
        if (item.name == action.text && item.place == agent.place &&
            (agent.place >= 0 ||
             Distance(item.position, agent.position) <= config_.pick_radius_m)) {
          hand = {item.id, item.name};
          items_.erase(items_.begin() + static_cast<long>(i));
          return;
        }
      }
      if (agent.place < 0) return Fail(agent, "no " + action.text + " within reach");
      const Place& place = town_.places[agent.place];
      for (size_t k = 0; k < place.items.size(); ++k) {
        if (place.items[k].name != action.text) continue;
        if (stock_[agent.place][k] <= 0) return Fail(agent, action.text + " is sold out here");
        if (agent.cash < place.items[k].price)
          return Fail(agent, absl::StrFormat("%s costs %.2f; cash is %.2f", action.text,
                                             place.items[k].price, agent.cash));
        agent.cash -= place.items[k].price;
        --stock_[agent.place][k];
        hand = {next_item_id_++, action.text};
        return;
      }
      return Fail(agent, action.text + " is not sold or lying in " + place.name);
    }
    case ActionKind::kPut: {
      HeldItem& hand = agent.hands[action.hand];
      if (hand.id == 0) return Fail(agent, absl::StrCat("hand ", action.hand, " is empty"));
      const double yaw = Radians(agent.yaw_deg);
      const Vec2 front = agent.position + Vec2{std::cos(yaw), std::sin(yaw)} * 0.5;
      items_.push_back({hand.id, hand.name, Blocked(front) ? agent.position : front, agent.place});
      hand = HeldItem{};
      return;
    }
    case ActionKind::kConverse:
      speech.emplace_back(index, action);
      return;
  }
}

void World::Speak(int index, const Action& action) {
  const Agent& speaker = agents_[index];
  const double range = action.amount > 0 ? action.amount : config_.speech_range_m;
  Utterance utterance{steps_, index, {}, action.text};
  for (size_t j = 0; j < agents_.size(); ++j) {
    Agent& other = agents_[j];
    if (static_cast<int>(j) == index || other.place != speaker.place ||
        Distance(other.position, speaker.position) > range)
      continue;
    other.heard.push_back(
        {index, action.text, speaker.position, steps_, FormatTime(TimeAt(steps_))});
    utterance.listeners.push_back(static_cast<int>(j));
  }
  if (!utterance.listeners.empty()) utterances_.push_back(std::move(utterance));
}

void World::Step(const std::vector<Action>& actions) {
  for (Agent& a : agents_) a.heard.clear();
  std::vector<std::pair<int, Action>> speech;
  static const Action kNone;
  for (size_t i = 0; i < agents_.size(); ++i)
    Apply(static_cast<int>(i), i < actions.size() ? actions[i] : kNone, speech);
  // Speech after all motion: heard where the listeners are at the end of the step.
  for (const auto& [speaker, action] : speech) Speak(speaker, action);
  ++steps_;
}

}  // namespace ella::sim
