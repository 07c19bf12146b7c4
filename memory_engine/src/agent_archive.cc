#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "agent_archive_impl.h"
#include "core/agent_state.h"
#include "core/key_codec.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

constexpr char kMagic[] = "ELLAAGT1";
constexpr size_t kMagicBytes = 8;
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kHeaderBytes = kMagicBytes + 4 + 4;
constexpr size_t kRecordHeaderBytes = 1 + 4 + 4;
constexpr uint8_t kEndMarker = 0xFF;
constexpr size_t kTrailerBytes = 1 + 8 + 4;
/// Larger than any key the server writes (agent ids and names are at most a few KiB).
constexpr uint32_t kMaxKeyBytes = 64u << 10;
/// Larger than any value the server writes (an image is at most 8 MiB, a voxel block less).
constexpr uint32_t kMaxValueBytes = 256u << 20;

void AppendLittleEndian(uint64_t v, size_t bytes, std::string& out) {
  for (size_t i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint64_t ReadLittleEndian(const char* p, size_t bytes) {
  uint64_t v = 0;
  for (size_t i = 0; i < bytes; ++i) v |= uint64_t{static_cast<uint8_t>(p[i])} << (8 * i);
  return v;
}

uint32_t Crc(uint32_t crc, absl::string_view bytes) {
  // zlib takes a uInt length: fed in pieces below 4 GiB.
  while (!bytes.empty()) {
    const size_t n = std::min<size_t>(bytes.size(), 1u << 30);
    crc = static_cast<uint32_t>(
        crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(n)));
    bytes.remove_prefix(n);
  }
  return crc;
}

void AppendRecord(uint8_t family, absl::string_view key, absl::string_view value,
                  std::string& out) {
  out.push_back(static_cast<char>(family));
  AppendLittleEndian(key.size(), 4, out);
  AppendLittleEndian(value.size(), 4, out);
  out.append(key.data(), key.size());
  out.append(value.data(), value.size());
}

absl::Status Malformed(uint64_t record, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("archive: record ", record, ": ", what));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Export

AgentExportImpl::AgentExportImpl(RocksStorage* storage, uint32_t internal_id, std::string agent_id)
    : storage_(storage),
      agent_id_(std::move(agent_id)),
      begin_(keys::AgentPrefix(internal_id)),
      end_(keys::AgentPrefixEnd(internal_id)),
      upper_(end_),
      snapshot_(storage->db()) {}

absl::StatusOr<bool> AgentExportImpl::Next(std::string& chunk, size_t max_bytes) {
  chunk.clear();
  if (stage_ == Stage::kDone) return false;
  if (stage_ == Stage::kHeader) {
    ASSIGN_OR_RETURN(std::optional<std::string> record,
                     storage_->Get(Family::kAgents, agent_id_, snapshot_.snapshot()));
    if (!record) return absl::NotFoundError(absl::StrCat("agent \"", agent_id_, "\" not found"));
    chunk.append(kMagic, kMagicBytes);
    AppendLittleEndian(kFormatVersion, 4, chunk);
    AppendLittleEndian(RocksStorage::kSchemaVersion, 4, chunk);
    AppendRecord(static_cast<uint8_t>(Family::kAgents), agent_id_, *record, chunk);
    ++records_;
    stage_ = Stage::kRecords;
  }
  while (stage_ == Stage::kRecords && chunk.size() < max_bytes) {
    if (iterator_ == nullptr) {
      if (family_ == std::size(kAgentFamilies)) {
        stage_ = Stage::kTrailer;
        break;
      }
      rocksdb::ReadOptions options;
      options.snapshot = snapshot_.snapshot();
      options.iterate_upper_bound = &upper_;
      options.fill_cache = false;  // a one-off scan should not evict the serving working set
      iterator_ = storage_->NewIterator(kAgentFamilies[family_], options);
      iterator_->Seek(begin_);
    }
    if (!iterator_->Valid()) {
      RETURN_IF_ERROR(FromRocks(iterator_->status(), "exporting the agent"));
      iterator_.reset();
      ++family_;
      continue;
    }
    const rocksdb::Slice key = iterator_->key(), value = iterator_->value();
    AppendRecord(static_cast<uint8_t>(kAgentFamilies[family_]),
                 absl::string_view(key.data() + begin_.size(), key.size() - begin_.size()),
                 absl::string_view(value.data(), value.size()), chunk);
    ++records_;
    iterator_->Next();
  }
  crc_ = Crc(crc_, chunk);
  if (stage_ == Stage::kTrailer) {
    chunk.push_back(static_cast<char>(kEndMarker));
    AppendLittleEndian(records_, 8, chunk);
    AppendLittleEndian(crc_, 4, chunk);
    stage_ = Stage::kDone;
  }
  bytes_ += chunk.size();
  return true;
}

// ---------------------------------------------------------------------------------------------
// Import

AgentImportImpl::AgentImportImpl(AgentRegistry* registry, RocksStorage* storage,
                                 const EngineLimits* limits, const ImportOptions& options,
                                 LoadAgent load)
    : registry_(registry),
      storage_(storage),
      limits_(limits),
      options_(options),
      load_(std::move(load)) {}

AgentImportImpl::~AgentImportImpl() {
  if (state_ != nullptr && !adopted_) {
    // Best effort: what an abandoned import wrote is unreachable either way (no agent record
    // names its internal id).
    (void)registry_->DiscardImport(*state_);
  }
}

absl::Status AgentImportImpl::Append(absl::string_view bytes) {
  if (!failure_.ok()) return failure_;
  pending_.append(bytes.data(), bytes.size());
  absl::Status status = Parse();
  if (!status.ok()) failure_ = status;
  return status;
}

absl::Status AgentImportImpl::Parse() {
  size_t at = 0;
  const auto consume = [&](size_t n) {
    if (stage_ != Stage::kTrailer) crc_ = Crc(crc_, absl::string_view(pending_).substr(at, n));
    at += n;
  };
  while (true) {
    const size_t available = pending_.size() - at;
    const char* p = pending_.data() + at;
    if (stage_ == Stage::kDone) {
      if (available > 0) {
        return absl::InvalidArgumentError("archive: bytes after the end of the archive");
      }
      break;
    }
    if (stage_ == Stage::kHeader) {
      if (available < kHeaderBytes) break;
      if (std::memcmp(p, kMagic, kMagicBytes) != 0) {
        return absl::InvalidArgumentError(
            "archive: not an agent archive (it must start with \"ELLAAGT1\"; write one with "
            "ellactl admin export)");
      }
      const uint64_t format = ReadLittleEndian(p + kMagicBytes, 4);
      const uint64_t schema = ReadLittleEndian(p + kMagicBytes + 4, 4);
      if (format != kFormatVersion) {
        return absl::InvalidArgumentError(absl::StrCat(
            "archive: format version ", format, "; this server reads version ", kFormatVersion));
      }
      if (schema != static_cast<uint64_t>(RocksStorage::kSchemaVersion)) {
        return absl::FailedPreconditionError(
            absl::StrCat("archive: written by a server of storage schema version ", schema,
                         "; this server has version ", RocksStorage::kSchemaVersion));
      }
      consume(kHeaderBytes);
      stage_ = Stage::kAgent;
      continue;
    }
    if (available < 1) break;
    const uint8_t family = static_cast<uint8_t>(p[0]);
    if (family == kEndMarker) {
      if (stage_ == Stage::kAgent) return Malformed(records_, "the archive holds no agent");
      stage_ = Stage::kTrailer;
      if (available < kTrailerBytes) break;
      const uint64_t count = ReadLittleEndian(p + 1, 8);
      const uint32_t crc = static_cast<uint32_t>(ReadLittleEndian(p + 9, 4));
      if (count != records_) {
        return absl::InvalidArgumentError(
            absl::StrCat("archive: its end names ", count, " records; ", records_, " were read"));
      }
      if (crc != crc_) {
        return absl::InvalidArgumentError("archive: checksum mismatch (the file is damaged)");
      }
      consume(kTrailerBytes);
      stage_ = Stage::kDone;
      continue;
    }
    if (available < kRecordHeaderBytes) break;
    const uint64_t key_bytes = ReadLittleEndian(p + 1, 4);
    const uint64_t value_bytes = ReadLittleEndian(p + 5, 4);
    if (key_bytes > kMaxKeyBytes) {
      return Malformed(records_,
                       absl::StrCat("key of ", key_bytes, " bytes (at most ", kMaxKeyBytes, ")"));
    }
    if (value_bytes > kMaxValueBytes) {
      return Malformed(records_, absl::StrCat("value of ", value_bytes, " bytes (at most ",
                                              kMaxValueBytes, ")"));
    }
    if (available < kRecordHeaderBytes + key_bytes + value_bytes) break;
    const absl::string_view key(p + kRecordHeaderBytes, key_bytes);
    const absl::string_view value(p + kRecordHeaderBytes + key_bytes, value_bytes);
    if (stage_ == Stage::kAgent) {
      RETURN_IF_ERROR(BeginAgent(family, key, value));
    } else {
      RETURN_IF_ERROR(AddRecord(family, key, value));
    }
    ++records_;
    consume(kRecordHeaderBytes + key_bytes + value_bytes);
  }
  pending_.erase(0, at);
  return absl::OkStatus();
}

absl::Status AgentImportImpl::BeginAgent(uint8_t family, absl::string_view key,
                                         absl::string_view value) {
  if (family != static_cast<uint8_t>(Family::kAgents)) {
    return Malformed(records_, "the first record must be the agent (family 1)");
  }
  ella::memory::storage::AgentRecord record;
  if (!record.ParseFromArray(value.data(), static_cast<int>(value.size())) ||
      record.agent_id() != key) {
    return Malformed(records_, "malformed agent record");
  }
  if (!options_.replace && registry_->Contains(record.agent_id())) {
    return ImportedAgentExists(record.agent_id());
  }
  absl::StatusOr<std::shared_ptr<AgentState>> state =
      registry_->ReserveForImport(std::move(record));
  if (!state.ok()) {
    return absl::Status(state.status().code(),
                        absl::StrCat("archive: agent record: ", state.status().message()));
  }
  state_ = *std::move(state);
  prefix_ = keys::AgentPrefix(state_->internal_id);
  stage_ = Stage::kRecords;
  return absl::OkStatus();
}

absl::Status AgentImportImpl::AddRecord(uint8_t family, absl::string_view key,
                                        absl::string_view value) {
  const auto known = std::find_if(std::begin(kAgentFamilies), std::end(kAgentFamilies),
                                  [&](Family f) { return static_cast<uint8_t>(f) == family; });
  if (known == std::end(kAgentFamilies)) {
    return Malformed(records_, absl::StrCat("unknown family ", int{family}));
  }
  std::string full_key = prefix_;
  full_key.append(key.data(), key.size());
  batch_.Put(storage_->handle(*known), full_key, rocksdb::Slice(value.data(), value.size()));
  if (batch_.GetDataSize() >= options_.batch_bytes) return Flush();
  return absl::OkStatus();
}

absl::Status AgentImportImpl::Flush() {
  if (batch_.Count() == 0) return absl::OkStatus();
  RETURN_IF_ERROR(storage_->Write(batch_));
  batch_.Clear();
  return absl::OkStatus();
}

absl::StatusOr<AgentInfo> AgentImportImpl::Finish() {
  if (!failure_.ok()) return failure_;
  if (stage_ != Stage::kDone) {
    failure_ = absl::InvalidArgumentError(absl::StrCat(
        "archive: truncated after ", records_, " records (no end record with count and checksum)"));
    return failure_;
  }
  absl::Status status = Flush();
  if (status.ok()) {
    status = load_(*state_);
    // Records the loaders cannot read came from the archive; other failures are the server's.
    if (status.code() == absl::StatusCode::kDataLoss) {
      status = absl::InvalidArgumentError(absl::StrCat("archive: ", status.message()));
    }
  }
  if (status.ok() && limits_->max_bytes_per_agent != 0) {
    absl::MutexLock agent_lock(&state_->mu);
    if (state_->quota_bytes() > limits_->max_bytes_per_agent) {
      status = absl::ResourceExhaustedError(absl::StrCat(
          "archive: agent \"", state_->record.agent_id(), "\" stores ", state_->quota_bytes(),
          " bytes, over this server's quota of ", limits_->max_bytes_per_agent,
          " bytes (--max-bytes-per-agent); raise the quota to import it"));
    }
  }
  if (status.ok()) status = registry_->Adopt(state_, options_.replace);
  if (!status.ok()) {
    failure_ = status;
    return status;
  }
  adopted_ = true;
  absl::MutexLock agent_lock(&state_->mu);
  return InfoOf(*state_);
}

}  // namespace ella::engine
