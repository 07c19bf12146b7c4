#pragma once

#include <memory>
#include <mutex>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "ella/engine/types.h"
#include "ella/memory/storage/records.pb.h"
#include "event_index.h"
#include "semantic_graph.h"

namespace ella::engine {

/// One agent as the engine holds it in memory. Readers take no lock: they read RocksDB
/// snapshots. Writers (id allocation, counts, last-access updates, deletion) hold `mu`, so an
/// agent's writes are serialised and never race its deletion.
struct AgentState {
  uint32_t internal_id = 0;  ///< immutable key prefix
  EmbeddingSpec embedding;   ///< immutable after creation

  std::mutex mu;
  ella::memory::storage::AgentRecord record;  ///< guarded by mu; as committed to RocksDB
  bool deleted = false;                       ///< guarded by mu
  /// Bytes of the agent's events in RocksDB (what max_bytes_per_agent limits); guarded by mu,
  /// recomputed at start-up.
  uint64_t stored_bytes = 0;
  /// Bytes of the agent's semantic records; guarded by mu, recomputed at start-up. The byte
  /// quota covers stored_bytes + semantic_bytes.
  uint64_t semantic_bytes = 0;

  /// The in-memory search index, filled from RocksDB at start-up. Writers hold `mu` and then
  /// index->mutex() exclusively around their RocksDB write (see EventIndex).
  std::unique_ptr<EventIndex> index;
  /// The semantic graph, filled from RocksDB at start-up. Writers hold `mu` and then
  /// semantic->mutex() exclusively around their RocksDB write.
  std::unique_ptr<SemanticGraph> semantic;
};

/// NOT_FOUND for an agent that does not exist (or was deleted meanwhile).
absl::Status AgentNotFound(absl::string_view agent_id);

/// Reports an agent in the public form.
AgentInfo ToAgentInfo(const ella::memory::storage::AgentRecord& record);

}  // namespace ella::engine
