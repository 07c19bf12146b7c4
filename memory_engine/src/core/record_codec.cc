#include "core/record_codec.h"

#include <bit>
#include <cstring>

#include "core/key_codec.h"

namespace ella::engine {

static_assert(std::endian::native == std::endian::little,
              "vectors are stored as little-endian float32: add a byte swap for this platform");

ella::memory::storage::EventRecord ToEventRecord(const Event& event) {
  ella::memory::storage::EventRecord record;
  record.set_created_at_us(event.created_at);
  if (event.location) {
    record.set_has_location(true);
    record.set_x(event.location->x);
    record.set_y(event.location->y);
    record.set_z(event.location->z);
  }
  record.set_place(event.place);
  record.set_description(event.description);
  record.set_kind(event.kind);
  for (const std::string& name : event.names) record.add_names(name);
  record.mutable_attributes()->insert(event.attributes.begin(), event.attributes.end());
  record.set_has_image(!event.image.empty());
  record.set_image_bytes(event.image.size());
  record.set_has_text_embedding(!event.text_embedding.empty());
  record.set_has_image_embedding(!event.image_embedding.empty());
  return record;
}

uint64_t StoredBytes(const ella::memory::storage::EventRecord& record,
                     const EmbeddingSpec& embedding) {
  uint64_t bytes = record.ByteSizeLong() + sizeof(TimeMicros);
  if (record.has_text_embedding()) bytes += uint64_t{embedding.text_dim} * sizeof(float);
  if (record.has_image_embedding()) bytes += uint64_t{embedding.image_dim} * sizeof(float);
  return bytes + record.image_bytes();
}

Event FromEventRecord(const ella::memory::storage::EventRecord& record, uint64_t event_id) {
  Event event;
  event.event_id = event_id;
  event.created_at = record.created_at_us();
  event.last_accessed_at = record.created_at_us();
  if (record.has_location()) event.location = Vec3{record.x(), record.y(), record.z()};
  event.place = record.place();
  event.description = record.description();
  event.kind = record.kind();
  event.names.assign(record.names().begin(), record.names().end());
  event.attributes.insert(record.attributes().begin(), record.attributes().end());
  return event;
}

std::string EncodeVector(std::span<const float> values) {
  std::string bytes(values.size() * sizeof(float), '\0');
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

bool DecodeVector(std::string_view bytes, std::vector<float>& out) {
  if (bytes.size() % sizeof(float) != 0) return false;
  out.resize(bytes.size() / sizeof(float));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return true;
}

std::string EncodeTime(TimeMicros time) {
  std::string bytes;
  keys::AppendBigEndian64(static_cast<uint64_t>(time), bytes);
  return bytes;
}

bool DecodeTime(std::string_view bytes, TimeMicros& out) {
  if (bytes.size() != 8) return false;
  out = static_cast<TimeMicros>(keys::ReadBigEndian64(bytes));
  return true;
}

}  // namespace ella::engine
