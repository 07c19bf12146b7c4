#pragma once

#include <rocksdb/db.h>
#include <rocksdb/write_batch.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/base/status_macros.h"

namespace ella::engine {

/// Column families, one per kind of record (DESIGN section 4).
enum class Family : size_t {
  kMeta = 0,  ///< schema version, id counters
  kAgents,    ///< agent_id -> AgentRecord
  kEvents,    ///< agent | event -> EventRecord
  kAccess,    ///< agent | event -> last access time (8 bytes), rewritten by retrieval
  kVectors,   ///< agent | event | modality -> float32 values
  kBlobs,     ///< agent | event -> encoded image (BlobDB: large values kept out of the LSM)
  kSemantic,  ///< agent | tag | ... -> semantic memory records (semantic_codec.h)
  kSpatial,   ///< agent | tag | ... -> voxel blocks, places, objects (spatial_codec.h)
  kCount,
};

/// The families whose keys start with an agent's internal id, in Family order.
inline constexpr Family kAgentFamilies[] = {Family::kEvents,  Family::kAccess,   Family::kVectors,
                                            Family::kBlobs,   Family::kSemantic, Family::kSpatial};

/// The RocksDB database of one server: opening with the schema check, the column families, and
/// writes that honour --sync-writes. RocksDB is the source of truth for everything the engine
/// holds in memory.
class RocksStorage {
 public:
  struct Config {
    std::string path;                      ///< data directory, created if missing
    bool sync_writes = false;              ///< fsync the WAL on every write (survives power loss)
    size_t block_cache_bytes = 64u << 20;  ///< shared LRU block cache
    /// Memtable of the spatial family (up to three are held while one flushes).
    size_t spatial_write_buffer_bytes = 256u << 20;
  };

  static constexpr int kSchemaVersion = 1;

  static absl::StatusOr<std::unique_ptr<RocksStorage>> Open(const Config& config);
  ~RocksStorage();
  RocksStorage(const RocksStorage&) = delete;
  RocksStorage& operator=(const RocksStorage&) = delete;

  rocksdb::ColumnFamilyHandle* handle(Family family) const {
    return handles_[static_cast<size_t>(family)];
  }
  rocksdb::DB* db() const { return db_; }

  /// Commits a batch atomically to the WAL (and fsyncs it with sync_writes).
  absl::Status Write(rocksdb::WriteBatch& batch);
  /// nullopt when the key is absent.
  absl::StatusOr<std::optional<std::string>> Get(Family family, const rocksdb::Slice& key,
                                                 const rocksdb::Snapshot* snapshot = nullptr);
  std::unique_ptr<rocksdb::Iterator> NewIterator(Family family,
                                                 const rocksdb::ReadOptions& options);

  /// Flushes memtables and syncs the WAL: on clean shutdown, so restarts are quick, and before
  /// measuring the data directory.
  absl::Status FlushAndSync();
  /// Flushes, then compacts every family down to its last level (old versions of rewritten
  /// records go), e.g. before measuring what the data really takes.
  absl::Status CompactAll();

 private:
  RocksStorage() = default;
  absl::Status CheckSchema();

  Config config_;
  rocksdb::DB* db_ = nullptr;
  std::array<rocksdb::ColumnFamilyHandle*, static_cast<size_t>(Family::kCount)> handles_{};
};

/// Converts a RocksDB status into an absl one, prefixed with what was being done.
absl::Status FromRocks(const rocksdb::Status& status, absl::string_view context);

/// Calls fn(key after `begin`, value) for each record of `family` in [begin, end) in key
/// order, stopping at the first error; `what` names the scan in RocksDB errors.
template <typename Fn>
absl::Status ForEachInRange(RocksStorage& storage, Family family, const std::string& begin,
                            const std::string& end, absl::string_view what, Fn fn) {
  rocksdb::Slice upper(end);
  rocksdb::ReadOptions options;
  options.iterate_upper_bound = &upper;
  std::unique_ptr<rocksdb::Iterator> it = storage.NewIterator(family, options);
  for (it->Seek(begin); it->Valid(); it->Next()) {
    const rocksdb::Slice key = it->key();
    RETURN_IF_ERROR(
        fn(std::string_view(key.data() + begin.size(), key.size() - begin.size()), it->value()));
  }
  return FromRocks(it->status(), what);
}

}  // namespace ella::engine
