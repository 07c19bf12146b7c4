#include "ella/engine/context.h"

#include <chrono>

#include "ella/base/status_macros.h"
#include "ella/engine/episodic/episodic_store.h"
#include "ella/engine/semantic/semantic_store.h"

namespace ella::engine {

absl::StatusOr<ContextResult> AssembleContext(EpisodicStore& episodic, SemanticStore& semantic,
                                              absl::string_view agent_id,
                                              const ContextQuery& query) {
  const auto start = std::chrono::steady_clock::now();
  if (query.text.empty()) return absl::InvalidArgumentError("text: required");
  // Knowledge first: it only reads, so a failure leaves no access marks behind.
  MultiHopQuery knowledge;
  knowledge.text = query.text;
  knowledge.top_k = query.top_items;
  knowledge.filter.valid_at = query.time;
  absl::StatusOr<MultiHopResult> items = semantic.MultiHop(agent_id, knowledge);
  ContextResult result;
  if (items.ok()) {
    result.items = std::move(items->results);
    result.seeds = std::move(items->seeds);
  } else if (!absl::IsInvalidArgument(items.status()) ||
             items.status().message().rfind("text: names no known node", 0) != 0) {
    return items.status();
  }
  // else: no knowledge matches the text at all; the events still answer.
  RetrievalQuery events;
  events.time = query.time;
  events.location = query.location;
  events.text = query.text;
  events.top_k = query.top_events;
  events.read_only = query.read_only;
  events.interrupted = query.interrupted;
  ASSIGN_OR_RETURN(RetrievalResult retrieved, episodic.Retrieve(agent_id, events));
  result.events = std::move(retrieved.results);
  result.elapsed_us = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                                std::chrono::steady_clock::now() - start)
                                                .count());
  return result;
}

}  // namespace ella::engine
