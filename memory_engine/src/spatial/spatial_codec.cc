#include "spatial/spatial_codec.h"

#include <algorithm>
#include <cstring>

#include "core/key_codec.h"

namespace ella::engine {
namespace spatial_keys {
namespace {

std::string Tagged(uint32_t agent, char tag) {
  std::string key = keys::AgentPrefix(agent);
  key.push_back(tag);
  return key;
}

void AppendSignFlipped(int32_t v, std::string& out) {
  keys::AppendBigEndian32(static_cast<uint32_t>(v) ^ 0x80000000u, out);
}

int32_t ReadSignFlipped(std::string_view bytes) {
  return static_cast<int32_t>(keys::ReadBigEndian32(bytes) ^ 0x80000000u);
}

}  // namespace

std::string Meta(uint32_t agent) { return Tagged(agent, kMeta); }

std::string Place(uint32_t agent, std::string_view place) {
  std::string key = Tagged(agent, kPlace);
  key.append(place);
  return key;
}

std::string VoxelBlock(uint32_t agent, uint32_t place_id, const perception::BlockIndex& block) {
  std::string key = Tagged(agent, kVoxels);
  keys::AppendBigEndian32(place_id, key);
  AppendSignFlipped(block.x, key);
  AppendSignFlipped(block.y, key);
  AppendSignFlipped(block.z, key);
  return key;
}

std::string Object(uint32_t agent, uint64_t object_id) {
  std::string key = Tagged(agent, kObject);
  keys::AppendBigEndian64(object_id, key);
  return key;
}

std::string TagBegin(uint32_t agent, char tag) { return Tagged(agent, tag); }
std::string TagEnd(uint32_t agent, char tag) { return Tagged(agent, static_cast<char>(tag + 1)); }

bool ParseVoxelBlock(std::string_view rest, uint32_t& place_id, perception::BlockIndex& block) {
  if (rest.size() != 4 * 4) return false;
  place_id = keys::ReadBigEndian32(rest);
  block = {ReadSignFlipped(rest.substr(4)), ReadSignFlipped(rest.substr(8)),
           ReadSignFlipped(rest.substr(12))};
  return true;
}

}  // namespace spatial_keys

namespace {
constexpr char kVoxelBlockVersion = 1;
constexpr size_t kBytesPerVoxel = 7;

void AppendFloats(const float* values, size_t n, std::string& out) {
  const size_t at = out.size();
  out.resize(at + n * sizeof(float));
  std::memcpy(out.data() + at, values, n * sizeof(float));  // x86-64 and arm64: little-endian
}

std::vector<float> ReadFloats(const std::string& bytes) {
  std::vector<float> values(bytes.size() / sizeof(float));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(float));
  return values;
}

}  // namespace

std::string EncodeVoxelBlock(const std::vector<perception::VoxelSample>& voxels) {
  // Planar: all indices, then all hits, then all colours. Neighbouring values are alike in each
  // plane (ascending indices, similar counts, one surface's colour), which compresses well.
  const size_t n = voxels.size();
  std::string out(1 + 2 + n * kBytesPerVoxel, '\0');
  auto* p = reinterpret_cast<uint8_t*>(out.data());
  p[0] = kVoxelBlockVersion;
  p[1] = static_cast<uint8_t>(n & 0xff);
  p[2] = static_cast<uint8_t>(n >> 8);
  uint8_t* index = p + 3;
  uint8_t* hits = index + 2 * n;
  uint8_t* rgb = hits + 2 * n;
  for (size_t i = 0; i < n; ++i) {
    const perception::VoxelSample& v = voxels[i];
    const auto h = static_cast<uint16_t>(std::min<uint32_t>(v.hits, 65535));
    index[2 * i] = static_cast<uint8_t>(v.index & 0xff);
    index[2 * i + 1] = static_cast<uint8_t>(v.index >> 8);
    hits[2 * i] = static_cast<uint8_t>(h & 0xff);
    hits[2 * i + 1] = static_cast<uint8_t>(h >> 8);
    rgb[3 * i] = v.r, rgb[3 * i + 1] = v.g, rgb[3 * i + 2] = v.b;
  }
  return out;
}

absl::StatusOr<std::vector<perception::VoxelSample>> DecodeVoxelBlock(std::string_view value) {
  const auto* p = reinterpret_cast<const uint8_t*>(value.data());
  if (value.size() < 3 || p[0] != kVoxelBlockVersion) {
    return absl::DataLossError("malformed voxel block record");
  }
  const size_t n = static_cast<size_t>(p[1] | (p[2] << 8));
  if (value.size() != 3 + n * kBytesPerVoxel) {
    return absl::DataLossError("malformed voxel block record");
  }
  const uint8_t* index = p + 3;
  const uint8_t* hits = index + 2 * n;
  const uint8_t* rgb = hits + 2 * n;
  std::vector<perception::VoxelSample> voxels(n);
  for (size_t i = 0; i < n; ++i) {
    perception::VoxelSample& v = voxels[i];
    v.index = static_cast<uint16_t>(index[2 * i] | (index[2 * i + 1] << 8));
    v.hits = static_cast<uint32_t>(hits[2 * i] | (hits[2 * i + 1] << 8));
    v.r = rgb[3 * i], v.g = rgb[3 * i + 1], v.b = rgb[3 * i + 2];
    if (v.index >= perception::kVoxelsPerBlock) {
      return absl::DataLossError("voxel index beyond the block in a stored record");
    }
  }
  return voxels;
}

ella::memory::storage::SpatialObjectRecord ToObjectRecord(const SpatialObject& object) {
  ella::memory::storage::SpatialObjectRecord r;
  r.set_place(object.place);
  r.set_tag(object.tag);
  r.set_dynamic(object.dynamic);
  std::vector<float> xyz;
  xyz.reserve(object.points.size() * 3);
  for (const Vec3& p : object.points) {
    xyz.insert(xyz.end(),
               {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
  }
  AppendFloats(xyz.data(), xyz.size(), *r.mutable_points());
  AppendFloats(object.feature.data(), object.feature.size(), *r.mutable_feature());
  r.set_first_seen_us(object.first_seen);
  r.set_last_seen_us(object.last_seen);
  r.set_observations(object.observations);
  return r;
}

SpatialObject FromObjectRecord(const ella::memory::storage::SpatialObjectRecord& record,
                               uint64_t object_id) {
  SpatialObject o;
  o.object_id = object_id;
  o.place = record.place();
  o.tag = record.tag();
  o.dynamic = record.dynamic();
  const std::vector<float> xyz = ReadFloats(record.points());
  for (size_t i = 0; i + 2 < xyz.size(); i += 3)
    o.points.push_back({xyz[i], xyz[i + 1], xyz[i + 2]});
  o.feature = ReadFloats(record.feature());
  o.first_seen = record.first_seen_us();
  o.last_seen = record.last_seen_us();
  o.observations = record.observations();
  return o;
}

}  // namespace ella::engine
