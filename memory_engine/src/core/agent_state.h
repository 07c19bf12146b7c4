#pragma once

#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "ella/engine/core/types.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {

/// One memory family's in-memory state of one agent (the event index, the semantic graph, the
/// spatial map), held by AgentState without knowing its type: each family builds its own (the
/// factories of AgentRegistry) and reaches it through a typed accessor in its own folder.
///
/// Locking: readers hold mutex() shared for a whole query; writers hold the agent's mutex and
/// then mutex() exclusively around their RocksDB write and the in-memory update.
class FamilyState {
 public:
  virtual ~FamilyState() = default;

  absl::Mutex& mutex() const ABSL_LOCK_RETURNED(mu_) { return mu_; }
  /// Set (under the exclusive lock) when the agent is deleted, so that a query that found the
  /// agent just before answers NOT_FOUND instead of reading records that are gone.
  bool dropped() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return dropped_; }
  void MarkDropped() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { dropped_ = true; }

 protected:
  FamilyState() = default;
  mutable absl::Mutex mu_;

 private:
  bool dropped_ ABSL_GUARDED_BY(mu_) = false;
};

/// One agent as the engine holds it in memory. Readers take no agent lock: they read RocksDB
/// snapshots under their family's shared lock. Writers (id allocation, counts, last-access
/// updates, deletion) hold `mu`, so an agent's writes are serialised and never race its deletion.
/// Lock order: AgentRegistry's mutex, then `mu`, then a family's mutex (FamilyState).
struct AgentState {
  uint32_t internal_id = 0;  ///< immutable key prefix
  EmbeddingSpec embedding;   ///< immutable after creation

  absl::Mutex mu;
  /// As committed to RocksDB.
  ella::memory::storage::AgentRecord record ABSL_GUARDED_BY(mu);
  bool deleted ABSL_GUARDED_BY(mu) = false;
  /// Bytes of the agent's events in RocksDB (what max_bytes_per_agent limits), recomputed at
  /// start-up.
  uint64_t stored_bytes ABSL_GUARDED_BY(mu) = 0;
  /// Bytes of the agent's semantic records, recomputed at start-up. The byte quota covers
  /// stored_bytes + semantic_bytes + spatial_bytes.
  uint64_t semantic_bytes ABSL_GUARDED_BY(mu) = 0;
  /// Bytes of the agent's spatial records (voxel blocks, objects), recomputed at start-up.
  uint64_t spatial_bytes ABSL_GUARDED_BY(mu) = 0;
  /// What max_bytes_per_agent limits.
  uint64_t quota_bytes() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    return stored_bytes + semantic_bytes + spatial_bytes;
  }

  /// The families' state, filled from RocksDB at start-up: the event index (episodic/
  /// event_index.h, IndexOf), the semantic graph (semantic/semantic_graph.h, GraphOf) and the
  /// spatial map (spatial/spatial_map.h, MapOf). Set once when the agent is built.
  std::unique_ptr<FamilyState> episodic, semantic, spatial;
};

/// NOT_FOUND for an agent that does not exist (or was deleted meanwhile).
absl::Status AgentNotFound(absl::string_view agent_id);
/// ALREADY_EXISTS for an import of an agent the server has, naming the way to replace it.
absl::Status ImportedAgentExists(absl::string_view agent_id);

/// RESOURCE_EXHAUSTED naming `field` when `delta` more bytes would take the agent past
/// max_bytes_per_agent (0: no quota).
absl::Status CheckByteQuota(const AgentState& agent, uint64_t max_bytes_per_agent, int64_t delta,
                            absl::string_view field) ABSL_EXCLUSIVE_LOCKS_REQUIRED(agent.mu);

/// Reports an agent in the public form (without its byte counts).
AgentInfo ToAgentInfo(const ella::memory::storage::AgentRecord& record);
/// The same with the byte counts.
AgentInfo InfoOf(const AgentState& agent) ABSL_EXCLUSIVE_LOCKS_REQUIRED(agent.mu);

}  // namespace ella::engine
