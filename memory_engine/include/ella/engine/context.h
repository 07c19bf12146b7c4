#pragma once

// What an agent puts in a prompt: the top episodic events and knowledge items for one query of
// time, place and text ("Things to consider for my schedule today.", paper section 4.3).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/episodic/retrieval.h"
#include "ella/engine/semantic/semantic_types.h"

namespace ella::engine {

class EpisodicStore;
class SemanticStore;

struct ContextQuery {
  TimeMicros time = 0;  ///< the retrieval time and the knowledge's as-of time
  std::optional<Vec3> location;
  std::string text;  ///< required
  uint32_t top_events = 10;
  uint32_t top_items = 10;
  bool read_only = false;  ///< do not mark the events as accessed
  /// Asked between units of work, as RetrievalQuery::interrupted.
  std::function<absl::Status()> interrupted;
};

struct ContextResult {
  std::vector<ScoredEvent> events;     ///< episodic retrieval (DESIGN section 5), exact
  std::vector<ScoredKnowledge> items;  ///< multi-hop knowledge valid at `time`
  std::vector<std::string> seeds;      ///< node keys the text named
  uint64_t elapsed_us = 0;
};

/// Runs the episodic retrieval and the multi-hop knowledge query of one context request.
absl::StatusOr<ContextResult> AssembleContext(EpisodicStore& episodic, SemanticStore& semantic,
                                              absl::string_view agent_id,
                                              const ContextQuery& query);

}  // namespace ella::engine
