#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/core/text_embedder.h"
#include "ella/engine/core/types.h"
#include "ella/engine/episodic/retrieval.h"

namespace ella::engine {

class AgentRegistry;
class FamilyState;
class RocksStorage;
class SearchPool;
struct AgentState;
struct Ranking;

/// Spatiotemporal episodic memory (paper section 4.2): events stored per agent in RocksDB, with
/// an in-memory index per agent for fast exact retrieval. Every write is one WriteBatch: all of a
/// request or nothing.
class EpisodicStore {
 public:
  /// `pool` lends large searches and the start-up encoding helper threads.
  EpisodicStore(RocksStorage* storage, const AgentRegistry* registry, const EngineLimits* limits,
                SearchPool* pool);
  ~EpisodicStore();

  /// A new agent's empty event index (AgentRegistry's factory for this family).
  static std::unique_ptr<FamilyState> NewAgentState(const EmbeddingSpec& embedding);

  /// Builds every agent's index from RocksDB (at start-up, before serving).
  absl::Status LoadIndexes();
  /// Builds one agent's index from RocksDB (LoadIndexes, and an agent being imported).
  absl::Status LoadIndex(AgentState& agent);

  /// Validates the whole batch, embeds what lacks embeddings, then stores it atomically.
  /// Returns the assigned ids in input order.
  absl::StatusOr<std::vector<uint64_t>> AddEvents(absl::string_view agent_id,
                                                  std::vector<Event> events);

  /// The full event (vectors and image included); NOT_FOUND if absent.
  absl::StatusOr<Event> GetEvent(absl::string_view agent_id, uint64_t event_id) const;

  struct ListPage {
    std::vector<Event> events;             ///< in event id (creation) order
    std::optional<uint64_t> resume_after;  ///< pass as `after_event_id` for the next page
  };
  /// Up to max_events events with id > after_event_id and created_at in `range`.
  absl::StatusOr<ListPage> ListEvents(absl::string_view agent_id, const TimeRange& range,
                                      uint64_t after_event_id, size_t max_events) const;

  /// Deletes every listed event (duplicates count once) and returns how many; NOT_FOUND, with
  /// nothing deleted, when any of them does not exist.
  absl::StatusOr<uint64_t> DeleteEvents(absl::string_view agent_id,
                                        std::span<const uint64_t> event_ids);

  /// Ranks the agent's events as DESIGN section 5 prescribes (query.mode picks how) and, unless
  /// read_only, durably sets last_accessed_at = query.time on the results.
  absl::StatusOr<RetrievalResult> Retrieve(absl::string_view agent_id, const RetrievalQuery& query);

  /// Ids of live events with a name that `matches` accepts, newest first, at most max_events.
  absl::StatusOr<std::vector<uint64_t>> EventsNamed(
      absl::string_view agent_id, const std::function<bool(const std::string&)>& matches,
      size_t max_events) const;

 private:
  absl::Status PrepareEvent(const AgentState& agent, Event& event, absl::string_view field) const;
  absl::Status TouchResults(AgentState& agent, TimeMicros time, RetrievalResult& result);
  /// Ranks with the reference scorer (mode kReference) or the index; fills `result` and
  /// loads the full ranked events from `reader`'s snapshot.
  absl::Status RankReference(AgentState& agent, const RetrievalQuery& query,
                             std::span<const float> text, std::span<const float> image,
                             RetrievalResult& result);
  absl::Status RankIndexed(const AgentState& agent, const RetrievalQuery& query,
                           std::span<const float> text, std::span<const float> image,
                           RetrievalResult& result);

  RocksStorage* storage_;
  const AgentRegistry* registry_;
  const EngineLimits* limits_;
  SearchPool* pool_;
};

}  // namespace ella::engine
