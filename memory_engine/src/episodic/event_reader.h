#pragma once

#include <rocksdb/db.h>

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/key_codec.h"
#include "core/rocks_storage.h"
#include "ella/engine/core/types.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {

/// One event whose stored embeddings a search needs.
struct VectorRequest {
  uint64_t event_id = 0;
  bool text = false;
  bool image = false;
};

/// The embeddings read for one VectorRequest (empty where not asked for).
struct FullVectors {
  std::vector<float> text, image;
};

/// Reads one agent's events from a single RocksDB snapshot, so a scan sees either all or none of
/// any concurrent batch.
class EventReader {
 public:
  EventReader(RocksStorage* storage, uint32_t agent);
  ~EventReader();
  EventReader(const EventReader&) = delete;
  EventReader& operator=(const EventReader&) = delete;

  /// The event with vectors and image; nullopt if absent.
  absl::StatusOr<std::optional<Event>> Load(uint64_t event_id) const;
  /// The full event from a record already read (e.g. by Scan): fetches only vectors and image.
  absl::StatusOr<Event> Complete(uint64_t event_id,
                                 const ella::memory::storage::EventRecord& record,
                                 TimeMicros last_accessed_at) const;

  /// The event's stored embeddings for the modalities asked for (left empty otherwise);
  /// DATA_LOSS when a vector promised by the record is missing.
  absl::Status ReadVectors(uint64_t event_id, bool text, bool image, std::vector<float>& text_out,
                           std::vector<float>& image_out) const;

  /// The stored embeddings of many events in one batched read; out[i] answers requests[i].
  absl::Status ReadVectors(std::span<const VectorRequest> requests,
                           std::vector<FullVectors>& out) const;

  /// What Scan passes per event: metadata and the last access time.
  struct ScanItem {
    uint64_t event_id = 0;
    const ella::memory::storage::EventRecord* record = nullptr;
    TimeMicros last_accessed_at = 0;
  };
  /// Visits events with id > after_event_id in id order until `visit` returns false.
  absl::Status Scan(uint64_t after_event_id, const std::function<bool(const ScanItem&)>& visit);

  /// During a Scan: the stored float32 bytes of the current event's embedding for `modality`,
  /// valid until the next call. Calls must follow the scan's id order; DATA_LOSS if the event's
  /// record promised a vector that is not there or is malformed.
  absl::StatusOr<rocksdb::Slice> VectorBytes(uint64_t event_id, keys::Modality modality);

 private:
  absl::Status ReadVector(uint64_t event_id, keys::Modality modality,
                          std::vector<float>& out) const;
  std::unique_ptr<rocksdb::Iterator> NewPrefixIterator(Family family) const;

  RocksStorage* storage_;
  uint32_t agent_;
  const rocksdb::Snapshot* snapshot_;
  std::string upper_bound_;
  rocksdb::Slice upper_bound_slice_;
  std::unique_ptr<rocksdb::Iterator> vectors_;  ///< lazily created lock-step cursor
};

}  // namespace ella::engine
