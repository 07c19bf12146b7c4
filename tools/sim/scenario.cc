#include "scenario.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ella/base/file.h"
#include "ella/base/status_macros.h"
#include "nlohmann/json.hpp"

namespace ella::sim {
namespace {

using nlohmann::json;

std::string ClockAt(const World& world, double offset_s) {
  return absl::FormatTime("%H:%M", world.Now() + absl::Seconds(offset_s), absl::UTCTimeZone());
}

std::set<int> MembersOf(const Town& town, const std::string& group) {
  std::set<int> out;
  for (size_t i = 0; i < town.characters.size(); ++i)
    if (town.characters[i].group == group) out.insert(static_cast<int>(i));
  return out;
}

/// Whether an utterance names the place, in any letter case.
bool Names(const std::string& content, const std::string& place) {
  return absl::StrContains(absl::AsciiStrToLower(content), absl::AsciiStrToLower(place));
}

}  // namespace

const char* ScenarioKindName(ScenarioKind kind) {
  return kind == ScenarioKind::kInfluenceBattle ? "influence_battle" : "leadership_quest";
}

absl::Status ValidateScenario(const Scenario& s, const Town& town) {
  auto bad = [](auto... parts) { return absl::InvalidArgumentError(absl::StrCat(parts...)); };
  if (!(s.duration_s > 0 && s.duration_s <= 7 * 86400))
    return bad("duration_s: expected (0, 7 days]");
  if (!(s.conversation.max_gap_s > 0)) return bad("conversation_max_gap_s: must be > 0");
  for (size_t i = 0; i < s.parties.size(); ++i) {
    const Party& p = s.parties[i];
    const std::string at = absl::StrCat("parties[", i, "]");
    if (town.FindGroup(p.group) < 0) return bad(at, ".group: no group ", p.group);
    if (town.FindPlace(p.place) < 0) return bad(at, ".place: no place ", p.place);
    if (!(p.start_s >= 0 && p.duration_s > 0 && p.start_s + p.duration_s <= s.duration_s))
      return bad(at, ": the party must lie within the scenario");
  }
  for (size_t i = 0; i < s.tasks.size(); ++i) {
    const GroupTask& t = s.tasks[i];
    const std::string at = absl::StrCat("tasks[", i, "]");
    if (town.FindGroup(t.group) < 0) return bad(at, ".group: no group ", t.group);
    const int leader = town.FindCharacter(t.leader);
    if (leader < 0 || town.characters[leader].group != t.group)
      return bad(at, ".leader: must be a member of ", t.group);
    if (town.FindPlace(t.place) < 0) return bad(at, ".place: no place ", t.place);
    if (t.items.empty()) return bad(at, ".items: empty");
    for (const ItemTarget& item : t.items)
      if (item.name.empty() || item.count < 1) return bad(at, ".items: need a name and count >= 1");
  }
  if (s.kind == ScenarioKind::kInfluenceBattle && s.parties.empty()) return bad("parties: empty");
  if (s.kind == ScenarioKind::kLeadershipQuest && s.tasks.empty()) return bad("tasks: empty");
  return absl::OkStatus();
}

std::string ScenarioToJson(const Scenario& s) {
  json j{{"kind", ScenarioKindName(s.kind)},
         {"duration_s", s.duration_s},
         {"conversation_max_gap_s", s.conversation.max_gap_s}};
  for (const Party& p : s.parties)
    j["parties"].push_back({{"group", p.group},
                            {"place", p.place},
                            {"start_s", p.start_s},
                            {"duration_s", p.duration_s}});
  for (const GroupTask& t : s.tasks) {
    json task{
        {"group", t.group}, {"leader", t.leader}, {"place", t.place}, {"items", json::array()}};
    for (const ItemTarget& item : t.items)
      task["items"].push_back({{"name", item.name}, {"count", item.count}});
    j["tasks"].push_back(task);
  }
  return j.dump(1);
}

absl::StatusOr<Scenario> ScenarioFromJson(const std::string& text, const Town& town) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return absl::InvalidArgumentError("scenario: not a JSON object");
  Scenario s;
  try {
    const std::string kind = j.at("kind").get<std::string>();
    if (kind == "influence_battle")
      s.kind = ScenarioKind::kInfluenceBattle;
    else if (kind == "leadership_quest")
      s.kind = ScenarioKind::kLeadershipQuest;
    else
      return absl::InvalidArgumentError("scenario.kind: influence_battle or leadership_quest");
    s.duration_s =
        j.value("duration_s", s.kind == ScenarioKind::kInfluenceBattle ? 21600.0 : 10800.0);
    s.conversation.max_gap_s = j.value("conversation_max_gap_s", s.conversation.max_gap_s);
    for (const json& p : j.value("parties", json::array()))
      s.parties.push_back({p.at("group").get<std::string>(), p.at("place").get<std::string>(),
                           p.at("start_s").get<double>(), p.value("duration_s", 1800.0)});
    for (const json& t : j.value("tasks", json::array())) {
      GroupTask task{t.at("group").get<std::string>(),
                     t.at("leader").get<std::string>(),
                     t.at("place").get<std::string>(),
                     {}};
      for (const json& item : t.at("items"))
        task.items.push_back({item.at("name").get<std::string>(), item.value("count", 1)});
      s.tasks.push_back(task);
    }
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("scenario: ", e.what()));
  }
  if (absl::Status st = ValidateScenario(s, town); !st.ok())
    return absl::InvalidArgumentError(absl::StrCat("scenario: ", st.message()));
  return s;
}

absl::StatusOr<Scenario> LoadScenario(const std::string& path, const Town& town) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ScenarioFromJson(text, town);
}

Scenario DefaultInfluenceBattle(const Town& town) {
  Scenario s;
  s.kind = ScenarioKind::kInfluenceBattle;
  s.duration_s = 21600;
  for (size_t g = 0; g < std::min<size_t>(2, town.groups.size()); ++g)
    s.parties.push_back({town.groups[g].name, town.groups[g].meeting_place, 21600 - 1800, 1800});
  return s;
}

Scenario DefaultLeadershipQuest(const Town& town) {
  Scenario s;
  s.kind = ScenarioKind::kLeadershipQuest;
  s.duration_s = 10800;
  std::vector<std::string> sold;
  for (const Place& p : town.places)
    for (const StoreItem& item : p.items)
      if (std::find(sold.begin(), sold.end(), item.name) == sold.end()) sold.push_back(item.name);
  size_t next = 0;
  for (const Group& g : town.groups) {
    if (g.members.empty() || sold.empty()) continue;
    GroupTask task{g.name, g.members.front(), g.meeting_place, {}};
    for (int k = 0; k < 3; ++k) task.items.push_back({sold[next++ % sold.size()], 1});
    s.tasks.push_back(task);
  }
  return s;
}

void ApplyScenarioGoals(const Scenario& s, World& world) {
  const Town& town = world.town();
  for (const Party& p : s.parties)
    for (int m : MembersOf(town, p.group))
      world.SetCommunityGoal(
          m,
          absl::StrCat("Your group ", p.group, " hosts a party at ", p.place, " from ",
                       ClockAt(world, p.start_s), " to ", ClockAt(world, p.start_s + p.duration_s),
                       " today. Go around town and invite as many people from outside your "
                       "group as you can."));
  for (const GroupTask& t : s.tasks) {
    std::vector<std::string> items;
    for (const ItemTarget& item : t.items)
      items.push_back(absl::StrCat(item.count, " ", item.name));
    for (int m : MembersOf(town, t.group)) {
      if (town.characters[m].name == t.leader)
        world.SetCommunityGoal(
            m, absl::StrCat("You lead ", t.group, ". By ", ClockAt(world, s.duration_s), ", buy ",
                            absl::StrJoin(items, ", "),
                            " from the town's stores and bring them to ", t.place,
                            ". Only you know this list: ask your group's members "
                            "to help."));
      else
        world.SetCommunityGoal(m, absl::StrCat("Help ", t.leader, ", the leader of ", t.group,
                                               ", with today's task."));
    }
  }
}

ScenarioMonitor::ScenarioMonitor(Scenario scenario, const World& world)
    : scenario_(std::move(scenario)),
      start_step_(world.steps()),
      present_(scenario_.parties.size()) {
  AfterStep(world);
}

void ScenarioMonitor::AfterStep(const World& world) {
  const double now = Elapsed(world);
  for (size_t i = 0; i < scenario_.parties.size(); ++i) {
    const Party& p = scenario_.parties[i];
    if (now < p.start_s || now >= p.start_s + p.duration_s) continue;
    const int place = world.town().FindPlace(p.place);
    for (size_t a = 0; a < world.agents().size(); ++a)
      if (world.agents()[a].place == place) present_[i].insert(static_cast<int>(a));
  }
}

json ScenarioMonitor::Informed(const World& world, const Party& party) const {
  const Town& town = world.town();
  std::set<int> known;
  json out = json::array();
  const auto learn = [&](int agent, int64_t step) {
    if (!known.insert(agent).second) return;
    out.push_back({{"agent", town.characters[agent].name},
                   {"time", World::FormatTime(world.TimeAt(step))},
                   {"elapsed_s", static_cast<double>(step - start_step_) * world.config().step_s}});
  };
  for (int m : MembersOf(town, party.group)) learn(m, start_step_);
  for (const Utterance& u : SinceStart(world)) {
    if (!Names(u.content, party.place)) continue;
    learn(u.speaker, u.step);
    for (int l : u.listeners) learn(l, u.step);
  }
  return out;
}

double ScenarioMonitor::Elapsed(const World& world) const {
  return static_cast<double>(world.steps() - start_step_) * world.config().step_s;
}

std::vector<Utterance> ScenarioMonitor::SinceStart(const World& world) const {
  std::vector<Utterance> out;
  for (const Utterance& u : world.utterances())
    if (u.step >= start_step_) out.push_back(u);
  return out;
}

bool ScenarioMonitor::Finished(const World& world) const {
  return Elapsed(world) >= scenario_.duration_s;
}

double ScenarioMonitor::ShowUpRate(const World& world) const {
  std::set<int> anyone;
  for (const auto& set : present_) anyone.insert(set.begin(), set.end());
  return world.agents().empty() ? 0.0 : static_cast<double>(anyone.size()) / world.agents().size();
}

int ScenarioMonitor::Delivered(const World& world, const GroupTask& task,
                               const ItemTarget& target) const {
  const int place = world.town().FindPlace(task.place);
  int found = 0;
  for (const LyingItem& item : world.items())
    found += item.place == place && item.name == target.name;
  for (const Agent& a : world.agents())
    if (a.place == place)
      for (const HeldItem& h : a.hands) found += h.id != 0 && h.name == target.name;
  return std::min(found, target.count);
}

double ScenarioMonitor::CompletionRate(const World& world) const {
  if (scenario_.tasks.empty()) return 0;
  double sum = 0;
  for (const GroupTask& t : scenario_.tasks) {
    int wanted = 0, got = 0;
    for (const ItemTarget& item : t.items) wanted += item.count, got += Delivered(world, t, item);
    sum += static_cast<double>(got) / wanted;
  }
  return sum / scenario_.tasks.size();
}

size_t ScenarioMonitor::ConversationCount(const World& world) const {
  return Counted(
      world, FindConversations(SinceStart(world), world.config().step_s, scenario_.conversation));
}

size_t ScenarioMonitor::Counted(const World& world,
                                const std::vector<Conversation>& conversations) const {
  if (scenario_.kind == ScenarioKind::kLeadershipQuest) return conversations.size();
  std::set<int> organisers;
  for (const Party& p : scenario_.parties)
    for (int m : MembersOf(world.town(), p.group)) organisers.insert(m);
  size_t n = 0;
  for (const Conversation& c : conversations)
    n += std::any_of(c.participants.begin(), c.participants.end(),
                     [&](int a) { return organisers.count(a) > 0; });
  return n;
}

std::string ScenarioMonitor::ReportJson(const World& world, bool partial) const {
  const Town& town = world.town();
  json report{{"scenario", ScenarioKindName(scenario_.kind)},
              {"town", town.name},
              {"agents", world.agents().size()},
              {"steps", world.steps()},
              {"start_step", start_step_},
              {"start_time", World::FormatTime(world.TimeAt(start_step_))},
              {"end_time", World::FormatTime(world.Now())},
              {"elapsed_s", Elapsed(world)},
              {"finished", Finished(world)},
              {"partial", partial}};
  const auto conversations =
      FindConversations(SinceStart(world), world.config().step_s, scenario_.conversation);
  json listed = json::array();
  for (const Conversation& c : conversations) {
    json names = json::array();
    for (int p : c.participants) names.push_back(town.characters[p].name);
    listed.push_back({{"start", World::FormatTime(world.TimeAt(c.first_step))},
                      {"end", World::FormatTime(world.TimeAt(c.last_step))},
                      {"utterances", c.utterances.size()},
                      {"participants", names}});
  }
  report["conversations"] = {
      {"count", Counted(world, conversations)},
      {"all", conversations.size()},
      {"utterances_heard", SinceStart(world).size()},
      {"definition",
       absl::StrCat("A conversation is a chain of heard utterances: each continues the latest "
                    "conversation its speaker spoke or listened in at most ",
                    scenario_.conversation.max_gap_s,
                    " s before, else starts one; it counts once two or more agents have spoken. ",
                    scenario_.kind == ScenarioKind::kInfluenceBattle
                        ? "Counted: those with an organiser among the participants."
                        : "Counted: all.")},
      {"list", listed}};
  if (scenario_.kind == ScenarioKind::kInfluenceBattle) {
    report["show_up_rate"] = ShowUpRate(world);
    json parties = json::array();
    for (size_t i = 0; i < scenario_.parties.size(); ++i) {
      const Party& p = scenario_.parties[i];
      json present = json::array();
      for (int a : present_[i]) present.push_back(town.characters[a].name);
      const absl::Time begun = world.TimeAt(start_step_);
      parties.push_back(
          {{"group", p.group},
           {"place", p.place},
           {"start", World::FormatTime(begun + absl::Seconds(p.start_s))},
           {"end", World::FormatTime(begun + absl::Seconds(p.start_s + p.duration_s))},
           {"present", present},
           {"informed", Informed(world, p)}});
    }
    report["parties"] = parties;
    report["informed_definition"] =
        "An agent knows of a party from the evaluation's start if it is one of the organisers, "
        "else from the first utterance it says or hears that names the party's place.";
  } else {
    report["completion_rate"] = CompletionRate(world);
    json groups = json::array();
    for (const GroupTask& t : scenario_.tasks) {
      json items = json::array();
      for (const ItemTarget& item : t.items)
        items.push_back(
            {{"name", item.name}, {"count", item.count}, {"delivered", Delivered(world, t, item)}});
      groups.push_back(
          {{"group", t.group}, {"leader", t.leader}, {"place", t.place}, {"items", items}});
    }
    report["groups"] = groups;
  }
  return report.dump(1);
}

}  // namespace ella::sim
