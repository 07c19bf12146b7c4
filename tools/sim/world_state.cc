#include "world_state.h"

#include <cmath>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "ella/base/file.h"
#include "ella/base/status_macros.h"
#include "nlohmann/json.hpp"

namespace ella::sim {
namespace {

using nlohmann::json;

std::optional<ActionStatus> ParseStatus(const std::string& name) {
  for (ActionStatus s : {ActionStatus::kSuccess, ActionStatus::kOngoing, ActionStatus::kCollide,
                         ActionStatus::kFail})
    if (name == ActionStatusName(s)) return s;
  return std::nullopt;
}

bool Finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

absl::Status CheckPlace(int place, const Town& town, const std::string& field) {
  if (place >= -1 && place < static_cast<int>(town.places.size())) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": place ", place, " is not one of the ",
                                                 town.places.size(), " places of the town"));
}

json HandToJson(const HeldItem& h) { return {{"id", h.id}, {"name", h.name}}; }

}  // namespace

absl::Status ValidateWorldState(const WorldState& state, const Town& town) {
  if (state.steps < 0) return absl::InvalidArgumentError("steps: must be >= 0");
  if (state.clock_skip < absl::ZeroDuration() || state.clock_skip == absl::InfiniteDuration())
    return absl::InvalidArgumentError("clock_skip_s: must be finite and >= 0");
  if (state.agents.size() != town.characters.size()) {
    return absl::InvalidArgumentError(absl::StrCat("agents: ", state.agents.size(),
                                                   " agents, but the town has ",
                                                   town.characters.size(), " characters"));
  }
  for (size_t i = 0; i < state.agents.size(); ++i) {
    const Agent& a = state.agents[i];
    const std::string field = absl::StrCat("agents[", i, "]");
    if (!Finite(a.position) || !std::isfinite(a.yaw_deg) || !std::isfinite(a.cash) ||
        !std::isfinite(a.pending_forward_m)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": position, yaw, cash and pending move must be finite"));
    }
    RETURN_IF_ERROR(CheckPlace(a.place, town, field + ".place"));
  }
  for (size_t i = 0; i < state.items.size(); ++i) {
    const std::string field = absl::StrCat("items[", i, "]");
    if (!Finite(state.items[i].position))
      return absl::InvalidArgumentError(field + ".position: must be finite");
    if (state.items[i].id <= 0 || state.items[i].id >= state.next_item_id) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".id: ", state.items[i].id, " is not in [1, next_item_id)"));
    }
    RETURN_IF_ERROR(CheckPlace(state.items[i].place, town, field + ".place"));
  }
  if (state.stock.size() != town.places.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "stock: ", state.stock.size(), " places, but the town has ", town.places.size()));
  }
  for (size_t p = 0; p < state.stock.size(); ++p) {
    if (state.stock[p].size() != town.places[p].items.size()) {
      return absl::InvalidArgumentError(absl::StrCat("stock[", p, "]: ", state.stock[p].size(),
                                                     " items, but ", town.places[p].name, " sells ",
                                                     town.places[p].items.size()));
    }
  }
  const int agents = static_cast<int>(state.agents.size());
  for (size_t i = 0; i < state.utterances.size(); ++i) {
    const Utterance& u = state.utterances[i];
    bool known = u.speaker >= 0 && u.speaker < agents;
    for (int l : u.listeners) known &= l >= 0 && l < agents;
    if (!known) {
      return absl::InvalidArgumentError(absl::StrCat(
          "utterances[", i, "]: speaker and listeners must be agents 0..", agents - 1));
    }
  }
  return absl::OkStatus();
}

std::string WorldStateToJson(const WorldState& state) {
  json agents = json::array(), items = json::array(), utterances = json::array();
  for (const Agent& a : state.agents) {
    agents.push_back({{"x", a.position.x},
                      {"y", a.position.y},
                      {"yaw_deg", a.yaw_deg},
                      {"place", a.place},
                      {"hands", {HandToJson(a.hands[0]), HandToJson(a.hands[1])}},
                      {"cash", a.cash},
                      {"pending_forward_m", a.pending_forward_m},
                      {"status", ActionStatusName(a.status)},
                      {"explanation", a.explanation},
                      {"community_goal", a.community_goal}});
  }
  for (const LyingItem& i : state.items) {
    items.push_back({{"id", i.id},
                     {"name", i.name},
                     {"x", i.position.x},
                     {"y", i.position.y},
                     {"place", i.place}});
  }
  for (const Utterance& u : state.utterances) {
    utterances.push_back({{"step", u.step},
                          {"speaker", u.speaker},
                          {"listeners", u.listeners},
                          {"content", u.content}});
  }
  const json j = {{"steps", state.steps},
                  {"clock_skip_s", absl::ToDoubleSeconds(state.clock_skip)},
                  {"next_item_id", state.next_item_id},
                  {"agents", agents},
                  {"items", items},
                  {"stock", state.stock},
                  {"utterances", utterances}};
  return j.dump();
}

absl::StatusOr<WorldState> WorldStateFromJson(const std::string& text, const Town& town) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return absl::InvalidArgumentError("world state: not a JSON object");
  WorldState s;
  try {
    s.steps = j.at("steps").get<int64_t>();
    s.clock_skip = absl::Seconds(j.at("clock_skip_s").get<double>());
    s.next_item_id = j.at("next_item_id").get<int64_t>();
    for (const json& a : j.at("agents")) {
      Agent agent;
      agent.position = {a.at("x").get<double>(), a.at("y").get<double>()};
      agent.yaw_deg = a.at("yaw_deg").get<double>();
      agent.place = a.at("place").get<int>();
      const json& hands = a.at("hands");
      if (!hands.is_array() || hands.size() != 2)
        return absl::InvalidArgumentError("world state: agents[].hands: two hands");
      for (size_t h = 0; h < 2; ++h)
        agent.hands[h] = {hands[h].at("id").get<int64_t>(), hands[h].at("name").get<std::string>()};
      agent.cash = a.at("cash").get<double>();
      agent.pending_forward_m = a.at("pending_forward_m").get<double>();
      const std::optional<ActionStatus> status = ParseStatus(a.at("status").get<std::string>());
      if (!status) {
        return absl::InvalidArgumentError(
            "world state: agents[].status: SUCCESS, ONGOING, COLLIDE or FAIL");
      }
      agent.status = *status;
      agent.explanation = a.at("explanation").get<std::string>();
      agent.community_goal = a.at("community_goal").get<std::string>();
      s.agents.push_back(std::move(agent));
    }
    for (const json& i : j.at("items")) {
      s.items.push_back({i.at("id").get<int64_t>(), i.at("name").get<std::string>(),
                         Vec2{i.at("x").get<double>(), i.at("y").get<double>()},
                         i.at("place").get<int>()});
    }
    s.stock = j.at("stock").get<std::vector<std::vector<int>>>();
    for (const json& u : j.at("utterances")) {
      s.utterances.push_back({u.at("step").get<int64_t>(), u.at("speaker").get<int>(),
                              u.at("listeners").get<std::vector<int>>(),
                              u.at("content").get<std::string>()});
    }
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("world state: ", e.what()));
  }
  if (absl::Status st = ValidateWorldState(s, town); !st.ok())
    return absl::InvalidArgumentError(absl::StrCat("world state: ", st.message()));
  return s;
}

absl::Status SaveWorldState(const WorldState& state, const std::string& path) {
  // Written beside and renamed, so a reader never sees half a state.
  const std::string partial = path + ".partial";
  std::ofstream out(partial);
  out << WorldStateToJson(state) << "\n";
  out.close();
  if (!out) return absl::UnavailableError("cannot write " + partial);
  if (std::rename(partial.c_str(), path.c_str()) != 0)
    return absl::UnavailableError(absl::StrCat("cannot rename ", partial, " to ", path));
  return absl::OkStatus();
}

absl::StatusOr<WorldState> LoadWorldState(const std::string& path, const Town& town) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  absl::StatusOr<WorldState> state = WorldStateFromJson(text, town);
  if (!state.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", state.status().message()));
  return state;
}

}  // namespace ella::sim
