#include "episodic/event_reader.h"

#include <tuple>

#include "absl/strings/str_cat.h"
#include "core/record_codec.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

/// Moves a forward cursor to the first key >= target; cheaper than Seek when targets increase.
void AdvanceTo(rocksdb::Iterator& it, const rocksdb::Slice& target) {
  while (it.Valid() && it.key().compare(target) < 0) it.Next();
}

}  // namespace

EventReader::EventReader(RocksStorage* storage, uint32_t agent)
    : storage_(storage),
      agent_(agent),
      snapshot_(storage->db()->GetSnapshot()),
      upper_bound_(keys::AgentPrefixEnd(agent)),
      upper_bound_slice_(upper_bound_) {}

EventReader::~EventReader() {
  vectors_.reset();
  storage_->db()->ReleaseSnapshot(snapshot_);
}

std::unique_ptr<rocksdb::Iterator> EventReader::NewPrefixIterator(Family family) const {
  rocksdb::ReadOptions options;
  options.snapshot = snapshot_;
  options.iterate_upper_bound = &upper_bound_slice_;
  options.prefix_same_as_start = true;
  return storage_->NewIterator(family, options);
}

absl::StatusOr<std::optional<Event>> EventReader::Load(uint64_t event_id) const {
  const std::string key = keys::EventKey(agent_, event_id);
  ASSIGN_OR_RETURN(std::optional<std::string> value,
                   storage_->Get(Family::kEvents, key, snapshot_));
  if (!value.has_value()) return std::optional<Event>();
  ella::memory::storage::EventRecord record;
  if (!record.ParseFromString(*value)) {
    return absl::DataLossError(absl::StrCat("malformed record of event ", event_id));
  }
  ASSIGN_OR_RETURN(std::optional<std::string> access,
                   storage_->Get(Family::kAccess, key, snapshot_));
  TimeMicros last_accessed_at = record.created_at_us();
  if (access.has_value() && !DecodeTime(*access, last_accessed_at)) {
    return absl::DataLossError(absl::StrCat("malformed access time of event ", event_id));
  }
  ASSIGN_OR_RETURN(Event event, Complete(event_id, record, last_accessed_at));
  return std::optional<Event>(std::move(event));
}

absl::StatusOr<Event> EventReader::Complete(uint64_t event_id,
                                            const ella::memory::storage::EventRecord& record,
                                            TimeMicros last_accessed_at) const {
  const std::string key = keys::EventKey(agent_, event_id);
  Event event = FromEventRecord(record, event_id);
  event.last_accessed_at = last_accessed_at;
  RETURN_IF_ERROR(ReadVectors(event_id, record.has_text_embedding(), record.has_image_embedding(),
                              event.text_embedding, event.image_embedding));
  if (record.has_image()) {
    ASSIGN_OR_RETURN(std::optional<std::string> image,
                     storage_->Get(Family::kBlobs, key, snapshot_));
    if (!image.has_value()) {
      return absl::DataLossError(absl::StrCat("missing image of event ", event_id));
    }
    event.image = std::move(*image);
  }
  return event;
}

absl::Status EventReader::ReadVector(uint64_t event_id, keys::Modality modality,
                                     std::vector<float>& out) const {
  ASSIGN_OR_RETURN(
      std::optional<std::string> bytes,
      storage_->Get(Family::kVectors, keys::VectorKey(agent_, event_id, modality), snapshot_));
  if (!bytes.has_value() || !DecodeVector(*bytes, out)) {
    return absl::DataLossError(absl::StrCat("missing or malformed vector of event ", event_id));
  }
  return absl::OkStatus();
}

absl::Status EventReader::ReadVectors(uint64_t event_id, bool text, bool image,
                                      std::vector<float>& text_out,
                                      std::vector<float>& image_out) const {
  if (text) {
    RETURN_IF_ERROR(ReadVector(event_id, keys::Modality::kText, text_out));
  }
  if (image) return ReadVector(event_id, keys::Modality::kImage, image_out);
  return absl::OkStatus();
}

absl::Status EventReader::ReadVectors(std::span<const VectorRequest> requests,
                                      std::vector<FullVectors>& out) const {
  out.assign(requests.size(), FullVectors{});
  std::vector<std::string> keys;
  std::vector<std::vector<float>*> targets;
  std::vector<uint64_t> owners;
  for (size_t i = 0; i < requests.size(); ++i) {
    const VectorRequest& r = requests[i];
    for (const auto& [wanted, modality, target] :
         {std::tuple{r.text, keys::Modality::kText, &out[i].text},
          std::tuple{r.image, keys::Modality::kImage, &out[i].image}}) {
      if (!wanted) continue;
      keys.push_back(keys::VectorKey(agent_, r.event_id, modality));
      targets.push_back(target);
      owners.push_back(r.event_id);
    }
  }
  if (keys.empty()) return absl::OkStatus();
  const std::vector<rocksdb::Slice> slices(keys.begin(), keys.end());
  std::vector<rocksdb::PinnableSlice> values(keys.size());
  std::vector<rocksdb::Status> statuses(keys.size());
  rocksdb::ReadOptions options;
  options.snapshot = snapshot_;
  storage_->db()->MultiGet(options, storage_->handle(Family::kVectors), keys.size(), slices.data(),
                           values.data(), statuses.data());
  for (size_t k = 0; k < keys.size(); ++k) {
    if (!statuses[k].ok() && !statuses[k].IsNotFound()) {
      return FromRocks(statuses[k], "reading vectors");
    }
    if (statuses[k].IsNotFound() ||
        !DecodeVector(std::string_view(values[k].data(), values[k].size()), *targets[k])) {
      return absl::DataLossError(absl::StrCat("missing or malformed vector of event ", owners[k]));
    }
  }
  return absl::OkStatus();
}

absl::Status EventReader::Scan(uint64_t after_event_id,
                               const std::function<bool(const ScanItem&)>& visit) {
  std::unique_ptr<rocksdb::Iterator> events = NewPrefixIterator(Family::kEvents);
  std::unique_ptr<rocksdb::Iterator> access = NewPrefixIterator(Family::kAccess);
  const std::string start = keys::EventKey(agent_, after_event_id + 1);
  events->Seek(start);
  access->Seek(start);
  ella::memory::storage::EventRecord record;
  for (; events->Valid(); events->Next()) {
    const std::optional<keys::EventKeyParts> parts =
        keys::ParseEventKey(events->key().ToStringView());
    if (!parts || parts->modality) return absl::DataLossError("malformed event key");
    if (!record.ParseFromArray(events->value().data(), static_cast<int>(events->value().size()))) {
      return absl::DataLossError(absl::StrCat("malformed record of event ", parts->event));
    }
    ScanItem item{parts->event, &record, record.created_at_us()};
    AdvanceTo(*access, events->key());
    if (access->Valid() && access->key() == events->key() &&
        !DecodeTime(access->value().ToStringView(), item.last_accessed_at)) {
      return absl::DataLossError(absl::StrCat("malformed access time of event ", parts->event));
    }
    if (!visit(item)) break;
  }
  RETURN_IF_ERROR(FromRocks(events->status(), "scanning events"));
  return FromRocks(access->status(), "scanning access times");
}

absl::StatusOr<rocksdb::Slice> EventReader::VectorBytes(uint64_t event_id,
                                                        keys::Modality modality) {
  const std::string key = keys::VectorKey(agent_, event_id, modality);
  if (!vectors_) {
    vectors_ = NewPrefixIterator(Family::kVectors);
    vectors_->Seek(key);
  } else {
    AdvanceTo(*vectors_, key);
  }
  if (!vectors_->Valid() || vectors_->key() != rocksdb::Slice(key)) {
    RETURN_IF_ERROR(FromRocks(vectors_->status(), "reading vectors"));
    return absl::DataLossError(absl::StrCat("missing vector of event ", event_id));
  }
  const rocksdb::Slice bytes = vectors_->value();
  if (bytes.size() % sizeof(float) != 0) {
    return absl::DataLossError(absl::StrCat("malformed vector of event ", event_id));
  }
  return bytes;
}

}  // namespace ella::engine
