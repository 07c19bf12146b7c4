#pragma once

#include <bitset>
#include <cstdint>
#include <unordered_map>
#include <vector>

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
  bool HasBlock(const perception::BlockIndex& block) const { return blocks_.contains(block); }
  size_t block_count() const { return blocks_.size(); }
  uint64_t voxel_count() const { return voxel_count_; }

  /// Marks the samples' voxels occupied and appends the voxel columns they lie in (once each).
  void Mark(const perception::BlockIndex& block, const std::vector<perception::VoxelSample>& voxels,
            std::vector<ColumnIndex>* columns);

  /// Appends the z indices of the occupied voxels of voxel column (x, y), unsorted.
  void ColumnVoxels(int32_t x, int32_t y, std::vector<int32_t>& out) const;

 private:
  using Occupancy = std::bitset<perception::kVoxelsPerBlock>;
  double voxel_size_m_;
  std::unordered_map<perception::BlockIndex, Occupancy, perception::BlockIndexHash> blocks_;
  std::unordered_map<uint64_t, std::vector<int32_t>> block_columns_;  ///< PackXy -> block z's
  uint64_t voxel_count_ = 0;
};

}  // namespace ella::engine
