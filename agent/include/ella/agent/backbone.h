#pragma once

// The agent's foundation model ("backbone"): exactly the paper's five calls, with typed inputs
// and outputs. An implementation sees only what the agent hands it — its character, the time,
// where it is, and what its memory returned — never the simulator's state, so that the memory
// configurations compared with the same backbone differ only in memory.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace ella::agent {

/// Who the agent is (its seed character).
struct Character {
  std::string name;
  std::string description;  ///< personality, occupation, lifestyle
  std::string home;         ///< the place it lives at
  std::vector<std::string> groups;
  std::string community_goal;  ///< "" when the community has none
};

/// An episodic event as retrieval returned it.
struct RecalledEvent {
  absl::Time time;
  std::string place;
  std::string description;
  std::vector<std::string> names;
};

/// A knowledge item as semantic memory returned it: subject predicate object (a node) or value
/// (a literal), and the item's sentence.
struct KnownFact {
  std::string subject, predicate, object, value;
  std::string text;
};

/// What the agent's memory returned for a decision: events and knowledge items.
struct Memories {
  std::vector<RecalledEvent> events;
  std::vector<KnownFact> knowledge;
};

/// One entry of a day's schedule.
struct Activity {
  absl::Time start, end;  ///< start < end
  std::string description;
  std::string place;  ///< a place the agent knows
};

struct DaySchedule {
  std::vector<Activity> activities;  ///< by start time, not overlapping
};

struct ScheduleRequest {
  Character character;
  absl::Time now;       ///< the start of the day being planned
  absl::TimeZone zone;  ///< the town's clock, for the times in prompts and answers
  Memories memories;    ///< Context("Things to consider for my schedule today.")
};

enum class ReactionKind {
  kNothing,         ///< carry on with the schedule
  kReviseSchedule,  ///< replace the rest of today's schedule
  kInteract,        ///< enter, pick, buy or put
  kConverse,        ///< start a conversation
};

struct ReactionRequest {
  Character character;
  absl::Time now;
  absl::TimeZone zone;
  std::string place;                ///< where the agent is
  Memories memories;                ///< Retrieve("Important things to react to.")
  std::vector<Activity> remaining;  ///< the rest of today's schedule
  std::vector<std::string> agents_in_view;
  std::vector<std::string> objects_in_view;
  std::vector<std::string> held;  ///< what the agent carries
};

struct Reaction {
  ReactionKind kind = ReactionKind::kNothing;
  std::string reason;             ///< why, for the agent's log
  std::vector<Activity> revised;  ///< kReviseSchedule: the rest of the day
  std::string action;             ///< kInteract: enter, pick, buy or put
  std::string target;             ///< kInteract: the object or building; kConverse: the agent
};

struct ConversationLine {
  std::string speaker;
  std::string text;
};

struct UtteranceRequest {
  Character character;
  absl::Time now;
  absl::TimeZone zone;
  std::string place;
  std::string partner;
  Memories memories;  ///< retrieval on the latest line, or "Things to chat about with NAME"
  std::vector<ConversationLine> conversation;  ///< so far, oldest first; empty when starting
  std::vector<Activity> remaining;             ///< the rest of today's schedule
};

struct Utterance {
  std::string text;
  bool ends_conversation = false;
};

struct SummaryRequest {
  Character character;
  absl::Time now;
  absl::TimeZone zone;
  std::vector<std::string> participants;
  std::vector<ConversationLine> conversation;
};

struct KnowledgeRequest {
  Character character;
  absl::Time now;
  absl::TimeZone zone;
  /// What was heard or summarised; a conversation as one "SPEAKER: line" per line.
  std::string text;
};

/// How much an observation matters to the agent (Generative Agents' importance, 1..10).
struct ImportanceRequest {
  Character character;
  absl::Time now;
  absl::TimeZone zone;
  std::string kind;         ///< the event's kind: observation, conversation, movement, action
  std::string description;  ///< the event's text
};

/// A fact for semantic memory: subject predicate object (another node) or value (a literal).
struct ExtractedFact {
  std::string subject, predicate, object, value;
  std::string text;  ///< the fact in a sentence
  float confidence = 1.0f;
};

/// How a backbone has fared: answers it had to ask again for, and decisions that fell back.
struct BackboneStats {
  uint64_t calls = 0;
  uint64_t retries = 0;    ///< attempts after a malformed answer or a failed request
  uint64_t fallbacks = 0;  ///< decisions that fell back to "no reaction"
};

class Backbone {
 public:
  virtual ~Backbone() = default;

  /// The day's schedule.
  virtual absl::StatusOr<DaySchedule> Schedule(const ScheduleRequest& request) = 0;
  /// One of the four reactions. Never fails: an unusable answer is "no reaction" (counted).
  virtual Reaction React(const ReactionRequest& request) = 0;
  /// The next line of a conversation.
  virtual absl::StatusOr<Utterance> Utter(const UtteranceRequest& request) = 0;
  /// A conversation in a sentence or two, for the summary event.
  virtual absl::StatusOr<std::string> Summarize(const SummaryRequest& request) = 0;
  /// The facts a text states, for semantic memory.
  virtual absl::StatusOr<std::vector<ExtractedFact>> ExtractKnowledge(
      const KnowledgeRequest& request) = 0;

  /// 1 (mundane) .. 10 (poignant), for the generative-agents memory mode's retrieval.
  virtual absl::StatusOr<int> RateImportance(const ImportanceRequest& request) = 0;

  virtual BackboneStats stats() const = 0;
};

}  // namespace ella::agent
