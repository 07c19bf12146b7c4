// The paper's controlled evaluations as scenario files, and the monitor that scores a run.
//
// Influence Battle: organiser groups each host a party at a place and time; show-up rate =
// agents inside any party's place at any step of that party ÷ all agents (organisers included,
// as in the paper); conversations = those with an organiser-group member among participants.
// Leadership Quest: each group's leader alone is told a list of items to bring to the group's
// place; completion = target items lying in or held inside that place when the scenario ends
// (each target counted at most as many times as asked) ÷ target items, averaged over groups;
// conversations = all of them. See conversations.h for what a conversation is.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "conversations.h"
#include "nlohmann/json.hpp"
#include "world.h"

namespace ella::sim {

enum class ScenarioKind { kInfluenceBattle, kLeadershipQuest };

struct Party {
  std::string group;         ///< the organising group
  std::string place;         ///< where the party is
  double start_s = 19800;    ///< from the scenario's start (default 5.5 h)
  double duration_s = 1800;  ///< 30 minutes, as in the paper
};

struct ItemTarget {
  std::string name;
  int count = 1;
};

struct GroupTask {
  std::string group;
  std::string leader;  ///< the only member told the items
  std::string place;   ///< where they must be brought
  std::vector<ItemTarget> items;
};

struct Scenario {
  ScenarioKind kind = ScenarioKind::kInfluenceBattle;
  double duration_s = 21600;  ///< 6 h (Influence Battle) or 3 h (Leadership Quest)
  std::vector<Party> parties;
  std::vector<GroupTask> tasks;
  ConversationConfig conversation;
};

const char* ScenarioKindName(ScenarioKind kind);
// Checks the scenario against a town: groups, places, leaders and items exist, times fit.
absl::Status ValidateScenario(const Scenario& scenario, const Town& town);
absl::StatusOr<Scenario> ScenarioFromJson(const std::string& json, const Town& town);
std::string ScenarioToJson(const Scenario& scenario);
absl::StatusOr<Scenario> LoadScenario(const std::string& path, const Town& town);

// Defaults drawn from a town: the first two groups organise (Influence Battle); every group gets
// three items sold in the town's stores (Leadership Quest).
Scenario DefaultInfluenceBattle(const Town& town);
Scenario DefaultLeadershipQuest(const Town& town);

// The scenario's instructions as community goals: organisers, leaders and helpers.
void ApplyScenarioGoals(const Scenario& scenario, World& world);

class ScenarioMonitor {
 public:
  ScenarioMonitor(Scenario scenario, const World& world);

  // Call after every world step.
  void AfterStep(const World& world);
  bool Finished(const World& world) const;
  // The report: metrics, their parts, and the conversation definition. `partial` marks a
  // report written because the run was stopped before the evaluation ended.
  std::string ReportJson(const World& world, bool partial = false) const;

  double ShowUpRate(const World& world) const;
  double CompletionRate(const World& world) const;
  size_t ConversationCount(const World& world) const;
  const Scenario& scenario() const { return scenario_; }

 private:
  int Delivered(const World& world, const GroupTask& task, const ItemTarget& target) const;
  // The conversations this evaluation counts, of those found.
  size_t Counted(const World& world, const std::vector<Conversation>& conversations) const;
  // Who knew of the party when (report["parties"][i]["informed"]), in the order they learnt.
  nlohmann::json Informed(const World& world, const Party& party) const;
  // Seconds since the scenario began, and the utterances since then.
  double Elapsed(const World& world) const;
  std::vector<Utterance> SinceStart(const World& world) const;

  Scenario scenario_;
  int64_t start_step_ = 0;              ///< the world's step when the scenario began
  std::vector<std::set<int>> present_;  ///< per party, agents seen inside during it
};

}  // namespace ella::sim
