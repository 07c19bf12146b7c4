#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/core/types.h"

namespace rocksdb {
class WriteBatch;
}

namespace ella::memory::storage {
class AgentRecord;
}

namespace ella::engine {

class FamilyState;
class RocksStorage;
struct AgentState;

/// Builds one memory family's empty in-memory state for a new or loaded agent.
using FamilyFactory = std::function<std::unique_ptr<FamilyState>(const EmbeddingSpec&)>;

/// One factory per family: the engine passes them in, so the registry knows no family.
struct FamilyFactories {
  FamilyFactory episodic;  ///< the event index
  FamilyFactory semantic;  ///< the semantic graph
  FamilyFactory spatial;   ///< the spatial map
};

/// The agents of one server. Each agent is a hard partition: its records live under its own
/// internal id prefix and no call reaches across agents.
class AgentRegistry {
 public:
  AgentRegistry(RocksStorage* storage, const EngineLimits* limits, FamilyFactories families);
  ~AgentRegistry();

  /// Reads every agent record; called once when the engine opens.
  absl::Status Load();

  /// ALREADY_EXISTS if taken; INVALID_ARGUMENT for a bad id or embedding spec.
  absl::StatusOr<AgentInfo> Create(const AgentSpec& spec, TimeMicros now);
  /// NOT_FOUND if absent.
  absl::StatusOr<AgentInfo> Get(absl::string_view agent_id) const;
  /// All agents, ordered by agent_id.
  std::vector<AgentInfo> List() const;
  /// Every agent's in-memory state (engine internal), ordered by agent_id.
  std::vector<std::shared_ptr<AgentState>> States() const;
  /// Deletes the agent and every record under it in one batch; NOT_FOUND if absent.
  absl::Status Delete(absl::string_view agent_id);

  /// The live state of an agent, for the engine's stores (NOT_FOUND if absent).
  absl::StatusOr<std::shared_ptr<AgentState>> Find(absl::string_view agent_id) const;
  bool Contains(absl::string_view agent_id) const;

  // Importing an agent (agent_archive.h): its records are written under a reserved internal
  // id while the agent does not exist yet, its families are loaded, then Adopt makes it visible.

  /// A state under a new internal id (the counter is persisted first, so a crash never reuses
  /// it) for `record`, whose agent id and embedding spec are checked. Not yet registered.
  absl::StatusOr<std::shared_ptr<AgentState>> ReserveForImport(
      ella::memory::storage::AgentRecord record);
  /// Deletes whatever an abandoned import wrote under the state's internal id.
  absl::Status DiscardImport(const AgentState& state);
  /// Registers an imported, loaded agent by writing its record. An agent of the same id is
  /// ALREADY_EXISTS, or with `replace` deleted in the same batch.
  absl::Status Adopt(std::shared_ptr<AgentState> state, bool replace);

 private:
  /// Deletes the records of imports a crash interrupted (their markers say which ids).
  absl::Status DiscardInterruptedImports();
  /// Adds deletions of every per-agent record under `internal_id` to `batch`.
  void DeleteRecords(uint32_t internal_id, rocksdb::WriteBatch& batch) const;
  /// A new agent's state with every family's empty state.
  std::shared_ptr<AgentState> NewState(uint32_t internal_id, const EmbeddingSpec& embedding) const;

  RocksStorage* storage_;
  const EngineLimits* limits_;
  FamilyFactories families_;
  mutable absl::Mutex mu_;
  std::map<std::string, std::shared_ptr<AgentState>, std::less<>> agents_ ABSL_GUARDED_BY(mu_);
  uint32_t next_internal_id_ ABSL_GUARDED_BY(mu_) = 1;
};

}  // namespace ella::engine
