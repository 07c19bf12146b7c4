#pragma once

// Keys and records of the spatial family. Every key is agent (4 bytes) | tag | rest:
//   'm'                                 -> SpatialMetaRecord (place and object id counters)
//   'p' | place name                    -> SpatialPlaceRecord
//   'v' | place id (BE4) | block x,y,z  -> voxel block (EncodeVoxelBlock); coordinates are
//                                          sign-flipped big-endian, so blocks sort by x, y, z
//   'o' | object id (BE8)               -> SpatialObjectRecord
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/spatial/spatial_types.h"
#include "ella/memory/storage/records.pb.h"
#include "ella/perception/voxel_layout.h"

namespace ella::engine {

namespace spatial_keys {
inline constexpr char kMeta = 'm', kPlace = 'p', kVoxels = 'v', kObject = 'o';
std::string Meta(uint32_t agent);
std::string Place(uint32_t agent, std::string_view place);
std::string VoxelBlock(uint32_t agent, uint32_t place_id, const perception::BlockIndex& block);
std::string Object(uint32_t agent, uint64_t object_id);
std::string TagBegin(uint32_t agent, char tag);
std::string TagEnd(uint32_t agent, char tag);
/// The place id and block of a voxel block key after agent | 'v'; false for another shape.
bool ParseVoxelBlock(std::string_view rest, uint32_t& place_id, perception::BlockIndex& block);
}  // namespace spatial_keys

/// Stored voxels of one block, by ascending index: a version byte, the count (uint16), then
/// planes of the indices and hits (little-endian uint16, hits saturating at 65535) and of
/// R, G, B: 7 bytes per voxel.
std::string EncodeVoxelBlock(const std::vector<perception::VoxelSample>& voxels);
absl::StatusOr<std::vector<perception::VoxelSample>> DecodeVoxelBlock(std::string_view value);

ella::memory::storage::SpatialObjectRecord ToObjectRecord(const SpatialObject& object);
SpatialObject FromObjectRecord(const ella::memory::storage::SpatialObjectRecord& record,
                               uint64_t object_id);

}  // namespace ella::engine
