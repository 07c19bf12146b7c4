#pragma once

#include <map>
#include <memory>
#include <shared_mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/core/types.h"
#include "ella/engine/spatial/spatial_types.h"

namespace ella::engine {

class RocksStorage;
struct AgentState;

/// The agents of one server. Each agent is a hard partition: its records live under its own
/// internal id prefix and no call reaches across agents.
class AgentRegistry {
 public:
  /// `spatial` configures each agent's spatial memory (null: the defaults).
  AgentRegistry(RocksStorage* storage, const EngineLimits* limits,
                const SpatialConfig* spatial = nullptr);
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

 private:
  RocksStorage* storage_;
  const EngineLimits* limits_;
  SpatialConfig spatial_;
  mutable std::shared_mutex mu_;  ///< guards agents_ and next_internal_id_
  std::map<std::string, std::shared_ptr<AgentState>, std::less<>> agents_;
  uint32_t next_internal_id_ = 1;
};

}  // namespace ella::engine
