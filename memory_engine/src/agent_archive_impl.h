#pragma once

// The engine's agent archives (ella/engine/agent_archive.h): a snapshot scan out, and a
// streaming parser in that writes under a reserved internal id until the agent is adopted.
#include <rocksdb/db.h>
#include <rocksdb/snapshot.h>
#include <rocksdb/write_batch.h>

#include <functional>
#include <memory>
#include <string>

#include "core/rocks_storage.h"
#include "ella/engine/agent_archive.h"
#include "ella/engine/core/agent_registry.h"

namespace ella::engine {

class AgentExportImpl final : public AgentExport {
 public:
  AgentExportImpl(RocksStorage* storage, uint32_t internal_id, std::string agent_id);
  absl::StatusOr<bool> Next(std::string& chunk, size_t max_bytes) override;
  uint64_t records() const override { return records_; }
  uint64_t bytes() const override { return bytes_; }

 private:
  enum class Stage { kHeader, kRecords, kTrailer, kDone };

  RocksStorage* storage_;
  std::string agent_id_;
  std::string begin_, end_;
  rocksdb::Slice upper_;  ///< end_, the iterators' upper bound
  rocksdb::ManagedSnapshot snapshot_;
  Stage stage_ = Stage::kHeader;
  size_t family_ = 0;  ///< index into kAgentFamilies
  std::unique_ptr<rocksdb::Iterator> iterator_;
  uint64_t records_ = 0, bytes_ = 0;
  uint32_t crc_ = 0;
};

class AgentImportImpl final : public AgentImport {
 public:
  /// Builds every family's in-memory state of the imported agent from its records.
  using LoadAgent = std::function<absl::Status(AgentState&)>;

  AgentImportImpl(AgentRegistry* registry, RocksStorage* storage, const EngineLimits* limits,
                  const ImportOptions& options, LoadAgent load);
  ~AgentImportImpl() override;
  absl::Status Append(absl::string_view bytes) override;
  absl::StatusOr<AgentInfo> Finish() override;
  uint64_t records() const override { return records_; }

 private:
  enum class Stage { kHeader, kAgent, kRecords, kTrailer, kDone };

  /// Consumes every complete item at the front of pending_.
  absl::Status Parse();
  absl::Status BeginAgent(uint8_t family, absl::string_view key, absl::string_view value);
  absl::Status AddRecord(uint8_t family, absl::string_view key, absl::string_view value);
  absl::Status Flush();

  AgentRegistry* registry_;
  RocksStorage* storage_;
  const EngineLimits* limits_;
  ImportOptions options_;
  LoadAgent load_;
  Stage stage_ = Stage::kHeader;
  std::string pending_;  ///< bytes received but not yet parsed
  uint64_t records_ = 0;
  uint32_t crc_ = 0;
  std::shared_ptr<AgentState> state_;  ///< set by the agent record
  std::string prefix_;                 ///< the reserved internal id's key prefix
  rocksdb::WriteBatch batch_;
  bool adopted_ = false;
  absl::Status failure_;  ///< the first error: every later call repeats it
};

}  // namespace ella::engine
