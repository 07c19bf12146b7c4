#pragma once

// One agent's whole memory as one portable file: for moving an agent between servers (shards)
// and for backing up one agent. The format (README, "Moving an agent"), integers little-endian:
//
//   "ELLAAGT1"                         magic, 8 bytes
//   u32 format version (1), u32 storage schema version
//   records: u8 family, u32 key size, u32 value size, key, value
//     the first is the agent (family 1): key = agent id, value = its AgentRecord
//     then families 2..7 (events, access, vectors, blobs, semantic, spatial) in key order,
//     each key without the server's 4-byte internal agent prefix
//   u8 0xFF, u64 record count (the agent's included), u32 CRC-32 (zlib) of every byte before
//   the 0xFF
//
// Values are the server's own storage records, so an archive is read by a server of the same
// storage schema version. Access tokens are not part of an agent's archive.
#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/types.h"

namespace ella::engine {

/// An archive being written from one consistent snapshot of the agent (writes that arrive
/// meanwhile are not in it).
class AgentExport {
 public:
  virtual ~AgentExport() = default;
  /// Replaces `chunk` with the archive's next bytes (about `max_bytes`, more when one record is
  /// larger); false once the archive is complete and `chunk` is empty.
  virtual absl::StatusOr<bool> Next(std::string& chunk, size_t max_bytes) = 0;
  /// Records and bytes written so far.
  virtual uint64_t records() const = 0;
  virtual uint64_t bytes() const = 0;
};

struct ImportOptions {
  bool replace = false;  ///< replace an agent of the same id instead of ALREADY_EXISTS
  /// Records are committed in batches of about this many bytes while the archive streams in
  /// (under an id no agent record names, so they stay invisible until Finish).
  size_t batch_bytes = 8u << 20;
};

/// An archive being read. Nothing of it is visible until Finish succeeds, and a failed or
/// abandoned import leaves nothing behind.
class AgentImport {
 public:
  virtual ~AgentImport() = default;
  /// The next bytes of the archive, in any pieces. INVALID_ARGUMENT naming the record for a
  /// malformed archive, FAILED_PRECONDITION for another schema version, ALREADY_EXISTS (as
  /// soon as the agent record is read) when the agent exists and replace was not asked for.
  virtual absl::Status Append(absl::string_view bytes) = 0;
  /// Checks the end of the archive (record count, checksum), builds the agent's indexes and
  /// makes it visible, replacing an agent of the same id when asked to, in one write.
  virtual absl::StatusOr<AgentInfo> Finish() = 0;
  /// Records read so far, the agent's own included.
  virtual uint64_t records() const = 0;
};

}  // namespace ella::engine
