#pragma once

// What the agent recalls for a decision, in each memory configuration the paper compares with
// the same backbone, perception and navigation (flag --memory-mode):
// - ella: Context — spatiotemporal episodic retrieval plus the semantic graph's knowledge;
// - generative-agents: one text-only stream (no image, no location) ranked by Generative
//   Agents' recency + importance + relevance, importance rated by the backbone on writing;
//   no semantic graph beyond the seed;
// - coela: no long-term retrieval: the last N observations and messages, plus the seed.
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/agent/agent.h"
#include "ella/agent/backbone.h"
#include "memory_port.h"
#include "seed.h"

namespace ella::agent {

class Recall {
 public:
  Recall(std::string agent_id, const Character* character, MemoryPort* memory, Backbone* backbone,
         const RecallConfig& config, std::vector<KnownFact> seed_facts);

  MemoryMode mode() const { return config_.mode; }

  /// The memories for a decision whose prompt is `prompt`, at `now` where the agent stands.
  absl::StatusOr<Memories> For(const std::string& prompt, absl::Time now, const v1::Vec3& location);

  /// The events of one step as this mode stores them: ella as they are; generative-agents text
  /// only, with the backbone's importance; coela none (they go to the window). Call once per
  /// event, in order.
  std::vector<v1::Event> Stored(std::vector<v1::Event> events, absl::Time now);

  /// Whether conversations' facts go into semantic memory (ella only).
  bool writes_knowledge() const { return config_.mode == MemoryMode::kElla; }

  /// A place's entrance as this memory knows it: a location fact (ella), or a location stated
  /// in a recalled text (the other modes).
  std::optional<PlaceLocation> LocationOf(const std::string& place, absl::Time now);

 private:
  absl::StatusOr<Memories> GenerativeAgents(const std::string& prompt, absl::Time now);
  Memories Window() const;

  std::string agent_id_;
  const Character* character_;
  MemoryPort* memory_;
  Backbone* backbone_;
  RecallConfig config_;
  std::vector<KnownFact> seed_facts_;
  std::deque<RecalledEvent> window_;  ///< coela's last observations and messages
};

}  // namespace ella::agent
