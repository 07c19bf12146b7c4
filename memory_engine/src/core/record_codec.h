#pragma once

// Conversions between the engine's public types and the values stored in RocksDB.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ella/engine/core/types.h"
#include "ella/memory/storage/records.pb.h"

namespace ella::engine {

ella::memory::storage::EventRecord ToEventRecord(const Event& event);
/// What an event costs in RocksDB: its record, last-access time, vectors and image (keys and
/// RocksDB overhead aside); the measure of max_bytes_per_agent.
uint64_t StoredBytes(const ella::memory::storage::EventRecord& record,
                     const EmbeddingSpec& embedding);
/// The event's metadata; vectors, image and last access are stored elsewhere.
Event FromEventRecord(const ella::memory::storage::EventRecord& record, uint64_t event_id);

/// float32 values as little-endian bytes.
std::string EncodeVector(std::span<const float> values);
/// false when the byte count is not a multiple of 4.
bool DecodeVector(std::string_view bytes, std::vector<float>& out);

/// Times as 8 big-endian bytes (two's complement).
std::string EncodeTime(TimeMicros time);
bool DecodeTime(std::string_view bytes, TimeMicros& out);

}  // namespace ella::engine
