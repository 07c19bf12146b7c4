#pragma once

#include <bitset>
#include <cstdint>
#include <vector>

#include "ella/base/flat_key_index.h"
#include "ella/perception/voxel_layout.h"

namespace ella::engine {

/// A voxel column: global voxel x and y.
struct ColumnIndex {
  int32_t x = 0, y = 0;
};

inline uint64_t PackXy(int32_t x, int32_t y) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
}

/// One place's volume grid as the engine holds it in memory: which voxels are occupied, by
/// hashed block, and which blocks each x-y column of blocks holds. Hits and colours stay in
/// RocksDB; the occupancy map needs only occupancy.
class VolumeGrid {
 public:
  explicit VolumeGrid(double voxel_size_m) : voxel_size_m_(voxel_size_m) {}

  double voxel_size_m() const { return voxel_size_m_; }
  bool HasBlock(const perception::BlockIndex& block) const {
    return block_numbers_.Contains(BlockKey(block.x, block.y, block.z));
  }
  size_t block_count() const { return occupancy_.size(); }
  uint64_t voxel_count() const { return voxel_count_; }

  /// Marks the samples' voxels occupied and appends the voxel columns they lie in (once each).
  void Mark(const perception::BlockIndex& block, const std::vector<perception::VoxelSample>& voxels,
            std::vector<ColumnIndex>* columns);

  /// Appends the z indices of the occupied voxels of voxel column (x, y), unsorted.
  void ColumnVoxels(int32_t x, int32_t y, std::vector<int32_t>& out) const;

 private:
  using Occupancy = std::bitset<perception::kVoxelsPerBlock>;
  /// 21 bits per axis, offset to be non-negative (block coordinates are within +-2^17).
  static uint64_t BlockKey(int64_t x, int64_t y, int64_t z) {
    constexpr int64_t kOffset = int64_t{1} << 20;
    return static_cast<uint64_t>(x + kOffset) << 42 | static_cast<uint64_t>(y + kOffset) << 21 |
           static_cast<uint64_t>(z + kOffset);
  }

  double voxel_size_m_;
  // Flat tables, not std::unordered_map: a node per block made every lookup a cache miss, and
  // the lookups of each integration were a twentieth of a walking community's memory-server time.
  FlatKeyIndex block_numbers_;                   ///< BlockKey -> block number
  std::vector<Occupancy> occupancy_;             ///< by block number
  FlatKeyIndex column_numbers_;                  ///< PackXy(block x, block y) -> column number
  std::vector<std::vector<int32_t>> column_zs_;  ///< by column number: its blocks' z, sorted
  uint64_t voxel_count_ = 0;
};

}  // namespace ella::engine
