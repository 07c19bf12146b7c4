#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ella/engine/agent_registry.h"
#include "ella/engine/episodic_store.h"
#include "ella/engine/limits.h"

namespace ella::engine {

class RocksStorage;

/// The memory database as a library: one RocksDB directory holding every agent's memory.
/// Thread-safe; gRPC knows nothing of it and it knows nothing of gRPC.
class Engine {
 public:
  struct Config {
    std::string data_dir;      ///< RocksDB directory, created if missing
    bool sync_writes = false;  ///< fsync the WAL before acknowledging (survives power loss)
    size_t block_cache_bytes = 64u << 20;  ///< RocksDB block cache shared by all families
    EngineLimits limits;                   ///< request size limits
    /// Threads (the calling one included) that work on one large retrieval; 0 = one per core.
    size_t search_threads = 0;
  };

  /// Opens (or creates) the database, loads the agent registry and builds every agent's search
  /// index from RocksDB. FAILED_PRECONDITION when the directory is used by another process or
  /// has another schema version.
  static absl::StatusOr<std::unique_ptr<Engine>> Open(const Config& config);
  ~Engine();

  AgentRegistry& agents() { return *agents_; }
  EpisodicStore& episodic() { return *episodic_; }
  const EngineLimits& limits() const { return config_.limits; }

  /// Flushes memtables and syncs the WAL (the destructor does too). The engine stays usable.
  absl::Status Flush();

 private:
  explicit Engine(const Config& config);

  Config config_;
  std::unique_ptr<RocksStorage> storage_;
  std::unique_ptr<AgentRegistry> agents_;
  std::unique_ptr<EpisodicStore> episodic_;
};

}  // namespace ella::engine
