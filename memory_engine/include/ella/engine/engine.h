#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ella/engine/agent_archive.h"
#include "ella/engine/context.h"
#include "ella/engine/core/access_tokens.h"
#include "ella/engine/core/agent_registry.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/episodic/episodic_store.h"
#include "ella/engine/semantic/semantic_store.h"
#include "ella/engine/spatial/spatial_store.h"

namespace ella::engine {

class RocksStorage;
class SearchPool;

/// The memory database as a library: one RocksDB directory holding every agent's memory.
/// Thread-safe; gRPC knows nothing of it and it knows nothing of gRPC.
class Engine {
 public:
  struct Config {
    std::string data_dir;      ///< RocksDB directory, created if missing
    bool sync_writes = false;  ///< fsync the WAL before acknowledging (survives power loss)
    size_t block_cache_bytes = 64u << 20;  ///< RocksDB block cache shared by all families
    /// RocksDB memtable of the spatial family, where voxel blocks are rewritten as frames
    /// arrive: up to three are held (one filling, two flushing).
    size_t spatial_write_buffer_bytes = 256u << 20;
    EngineLimits limits;  ///< request size limits
    /// Threads (the calling one included) that work on one large retrieval; 0 = one per core.
    size_t search_threads = 0;
    SpatialConfig spatial;  ///< occupancy map, planner, object and region layers
    /// HMAC-SHA256 key that signs new tokens, so every server given the same key accepts them
    /// (the shards of one deployment). Empty: plain tokens, valid on this server only. At
    /// least 32 bytes.
    std::string token_signing_key;
  };

  /// Opens (or creates) the database, loads the agent registry and builds every agent's search
  /// index from RocksDB. FAILED_PRECONDITION when the directory is used by another process or
  /// has another schema version; INVALID_ARGUMENT naming token_signing_key when it is
  /// shorter than 32 bytes.
  static absl::StatusOr<std::unique_ptr<Engine>> Open(const Config& config);
  ~Engine();

  AgentRegistry& agents() { return *agents_; }
  EpisodicStore& episodic() { return *episodic_; }
  SemanticStore& semantic() { return *semantic_; }
  SpatialStore& spatial() { return *spatial_; }
  AccessTokens& tokens() { return *tokens_; }
  const EngineLimits& limits() const { return config_.limits; }

  /// Episodic events and knowledge items for one prompt (context.h).
  absl::StatusOr<ContextResult> Context(absl::string_view agent_id, const ContextQuery& query) {
    return AssembleContext(*episodic_, *semantic_, agent_id, query);
  }

  /// Flushes memtables and syncs the WAL (the destructor does too). The engine stays usable.
  absl::Status Flush();
  /// Flush plus a full compaction: superseded versions of rewritten records (voxel blocks,
  /// last-access times) are dropped and the rest is compressed in the last level.
  absl::Status Compact();

  /// Writes a consistent copy of the database to `out_dir` while serving (a RocksDB
  /// checkpoint); opening an engine on it restores everything. Returns the copy's size in
  /// bytes. INVALID_ARGUMENT for an empty path, ALREADY_EXISTS when out_dir exists,
  /// FAILED_PRECONDITION when its parent does not.
  absl::StatusOr<uint64_t> Checkpoint(const std::string& out_dir);

  /// One agent's whole memory as an archive (agent_archive.h), from a snapshot taken now.
  /// NOT_FOUND if the agent does not exist.
  absl::StatusOr<std::unique_ptr<AgentExport>> ExportAgent(absl::string_view agent_id);
  /// Reads an archive into a new agent of the id it names, or, with `options.replace`, in place
  /// of an existing one.
  std::unique_ptr<AgentImport> ImportAgent(const ImportOptions& options);

 private:
  explicit Engine(const Config& config);

  Config config_;
  std::unique_ptr<RocksStorage> storage_;
  std::unique_ptr<AgentRegistry> agents_;
  /// Helper threads of large searches, lent to the episodic and semantic stores.
  std::unique_ptr<SearchPool> search_pool_;
  std::unique_ptr<EpisodicStore> episodic_;
  std::unique_ptr<SemanticStore> semantic_;
  std::unique_ptr<SpatialStore> spatial_;
  std::unique_ptr<AccessTokens> tokens_;
};

}  // namespace ella::engine
