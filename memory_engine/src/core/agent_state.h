#pragma once

#include <memory>
#include <mutex>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/types.h"
#include "ella/memory/storage/records.pb.h"
#include "episodic/event_index.h"
#include "semantic/semantic_graph.h"
#include "spatial/spatial_map.h"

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
  /// Bytes of the agent's spatial records (voxel blocks, objects); guarded by mu, recomputed
  /// at start-up.
  uint64_t spatial_bytes = 0;
  /// What max_bytes_per_agent limits (the caller holds mu).
  uint64_t quota_bytes() const { return stored_bytes + semantic_bytes + spatial_bytes; }

  /// The in-memory search index, filled from RocksDB at start-up. Writers hold `mu` and then
  /// index->mutex() exclusively around their RocksDB write (see EventIndex).
  std::unique_ptr<EventIndex> index;
  /// The semantic graph, filled from RocksDB at start-up. Writers hold `mu` and then
  /// semantic->mutex() exclusively around their RocksDB write.
  std::unique_ptr<SemanticGraph> semantic;
  /// Volume grids, occupancy maps and objects, filled from RocksDB at start-up; locked like
  /// the semantic graph (SpatialMap).
  std::unique_ptr<SpatialMap> spatial;
};

/// NOT_FOUND for an agent that does not exist (or was deleted meanwhile).
absl::Status AgentNotFound(absl::string_view agent_id);

/// RESOURCE_EXHAUSTED naming `field` when `delta` more bytes would take the agent past
/// max_bytes_per_agent (0: no quota); the caller holds agent.mu.
absl::Status CheckByteQuota(const AgentState& agent, uint64_t max_bytes_per_agent, int64_t delta,
                            absl::string_view field);

/// Reports an agent in the public form.
AgentInfo ToAgentInfo(const ella::memory::storage::AgentRecord& record);

}  // namespace ella::engine
