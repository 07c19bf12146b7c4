#include "core/rocks_storage.h"

#include <rocksdb/cache.h>
#include <rocksdb/filter_policy.h>
#include <rocksdb/slice_transform.h>
#include <rocksdb/table.h>

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/key_codec.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

constexpr std::array<const char*, static_cast<size_t>(Family::kCount)> kFamilyNames = {
    "default", "agents", "events", "access", "vectors", "blobs", "semantic", "spatial"};
constexpr char kSchemaVersionKey[] = "schema_version";
constexpr size_t kMinBlobBytes = 4096;  ///< images below this stay inline in the SST files

rocksdb::ColumnFamilyOptions FamilyOptions(Family family, const RocksStorage::Config& config,
                                           const std::shared_ptr<rocksdb::Cache>& cache) {
  rocksdb::ColumnFamilyOptions options;
  rocksdb::BlockBasedTableOptions table;
  table.block_cache = cache;
  if (family != Family::kMeta && family != Family::kAgents) {
    // Per-agent families: every read is within one agent's prefix.
    options.prefix_extractor.reset(rocksdb::NewFixedPrefixTransform(keys::kAgentPrefixBytes));
    table.filter_policy.reset(rocksdb::NewBloomFilterPolicy(10));
    table.whole_key_filtering = true;
  }
  options.table_factory.reset(rocksdb::NewBlockBasedTableFactory(table));
  if (family == Family::kSpatial) {
    // Voxel blocks are rewritten as frames arrive and dominate an agent's bytes: LZ4 while
    // they churn, ZSTD once they settle in the last level.
    options.compression = rocksdb::kLZ4Compression;
    options.bottommost_compression = rocksdb::kZSTD;
    // A walking community rewrites the same few thousand blocks per agent over and over: with
    // the default 64 MB memtable it flushed every 5 s (2 MB left of each 64 MB once rewrites
    // collapsed), and every fourth flush rewrote the whole first level, 14 bytes compacted per
    // byte flushed. A larger memtable collapses more rewrites, and eight files in level 0
    // before compacting spread the first level's rewrite over twice the flushes.
    options.write_buffer_size = config.spatial_write_buffer_bytes;
    options.max_write_buffer_number = 3;
    options.level0_file_num_compaction_trigger = 8;
  }
  if (family == Family::kBlobs) {
    options.enable_blob_files = true;
    options.min_blob_size = kMinBlobBytes;
  }
  return options;
}

}  // namespace

absl::Status FromRocks(const rocksdb::Status& status, absl::string_view context) {
  if (status.ok()) return absl::OkStatus();
  const std::string message = absl::StrCat(context, ": ", status.ToString());
  if (status.IsCorruption()) return absl::DataLossError(message);
  if (status.IsNoSpace()) return absl::ResourceExhaustedError(message);
  if (status.IsBusy() || status.IsTryAgain() || status.IsTimedOut()) {
    return absl::UnavailableError(message);
  }
  if (status.IsNotFound()) return absl::NotFoundError(message);
  return absl::InternalError(message);
}

absl::StatusOr<std::unique_ptr<RocksStorage>> RocksStorage::Open(const Config& config) {
  if (config.path.empty()) return absl::InvalidArgumentError("data_dir: must not be empty");
  if (config.spatial_write_buffer_bytes < (size_t{1} << 20)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "spatial_write_buffer_bytes: at least 1 MiB (--spatial-write-buffer-mb 1), got ",
        config.spatial_write_buffer_bytes, " bytes"));
  }
  std::unique_ptr<RocksStorage> storage(new RocksStorage());
  storage->config_ = config;

  rocksdb::DBOptions options;
  options.create_if_missing = true;
  options.create_missing_column_families = true;
  options.IncreaseParallelism(2);
  const auto cache = rocksdb::NewLRUCache(config.block_cache_bytes);

  std::vector<rocksdb::ColumnFamilyDescriptor> families;
  for (size_t i = 0; i < kFamilyNames.size(); ++i) {
    families.emplace_back(kFamilyNames[i], FamilyOptions(static_cast<Family>(i), config, cache));
  }
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  const rocksdb::Status status =
      rocksdb::DB::Open(options, config.path, families, &handles, &storage->db_);
  if (!status.ok()) {
    if (status.IsIOError() && status.ToString().find("lock") != std::string::npos) {
      return absl::FailedPreconditionError(absl::StrCat(
          "data directory ", config.path, " is in use by another process: ", status.ToString()));
    }
    return FromRocks(status, absl::StrCat("opening data directory ", config.path));
  }
  for (size_t i = 0; i < handles.size(); ++i) storage->handles_[i] = handles[i];
  RETURN_IF_ERROR(storage->CheckSchema());
  return storage;
}

absl::Status RocksStorage::CheckSchema() {
  ASSIGN_OR_RETURN(std::optional<std::string> version, Get(Family::kMeta, kSchemaVersionKey));
  const std::string expected = std::to_string(kSchemaVersion);
  if (!version.has_value()) {
    // A new database: nothing but the schema record can be in it yet.
    std::unique_ptr<rocksdb::Iterator> it = NewIterator(Family::kAgents, rocksdb::ReadOptions());
    it->SeekToFirst();
    if (it->Valid()) {
      return absl::DataLossError("data directory has agents but no schema version record");
    }
    rocksdb::WriteBatch batch;
    batch.Put(handle(Family::kMeta), kSchemaVersionKey, expected);
    return Write(batch);
  }
  if (*version != expected) {
    return absl::FailedPreconditionError(absl::StrCat(
        "data directory has schema version ", *version, "; this server reads version ", expected));
  }
  return absl::OkStatus();
}

RocksStorage::~RocksStorage() {
  if (db_ == nullptr) return;
  (void)FlushAndSync();
  for (rocksdb::ColumnFamilyHandle* h : handles_) {
    if (h != nullptr) (void)db_->DestroyColumnFamilyHandle(h);
  }
  (void)db_->Close();
  delete db_;
}

absl::Status RocksStorage::Write(rocksdb::WriteBatch& batch) {
  rocksdb::WriteOptions options;
  options.sync = config_.sync_writes;
  return FromRocks(db_->Write(options, &batch), "write");
}

absl::StatusOr<std::optional<std::string>> RocksStorage::Get(Family family,
                                                             const rocksdb::Slice& key,
                                                             const rocksdb::Snapshot* snapshot) {
  rocksdb::ReadOptions options;
  options.snapshot = snapshot;
  std::string value;
  const rocksdb::Status status = db_->Get(options, handle(family), key, &value);
  if (status.IsNotFound()) return std::optional<std::string>();
  if (!status.ok()) return FromRocks(status, "read");
  return std::optional<std::string>(std::move(value));
}

std::unique_ptr<rocksdb::Iterator> RocksStorage::NewIterator(Family family,
                                                             const rocksdb::ReadOptions& options) {
  return std::unique_ptr<rocksdb::Iterator>(db_->NewIterator(options, handle(family)));
}

absl::Status RocksStorage::FlushAndSync() {
  std::vector<rocksdb::ColumnFamilyHandle*> all(handles_.begin(), handles_.end());
  RETURN_IF_ERROR(FromRocks(db_->Flush(rocksdb::FlushOptions(), all), "flush"));
  return FromRocks(db_->SyncWAL(), "sync WAL");
}

absl::Status RocksStorage::CompactAll() {
  RETURN_IF_ERROR(FlushAndSync());
  rocksdb::CompactRangeOptions options;
  options.bottommost_level_compaction = rocksdb::BottommostLevelCompaction::kForce;
  for (rocksdb::ColumnFamilyHandle* handle : handles_) {
    RETURN_IF_ERROR(FromRocks(db_->CompactRange(options, handle, nullptr, nullptr), "compact"));
  }
  return absl::OkStatus();
}

}  // namespace ella::engine
