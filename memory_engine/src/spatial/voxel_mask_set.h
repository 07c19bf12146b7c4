#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ella/base/flat_key_index.h"

namespace ella::engine {

/// A set of voxels (integer x, y, z) held as bricks of 4 x 4 x 4 voxels with a 64-bit mask
/// each. "Is a voxel of the set within one voxel of v?" then costs a lookup per brick that
/// the 3 x 3 x 3 cube around v touches (3.4 on average, usually one hit in v's own brick)
/// instead of one per voxel of the cube: the object layer asks it for every sampled point of
/// every observation against every object it may merge into.
class VoxelMaskSet {
 public:
  explicit VoxelMaskSet(size_t expected_voxels = 0) : bricks_(expected_voxels) {}

  void Insert(int64_t x, int64_t y, int64_t z);
  bool Contains(int64_t x, int64_t y, int64_t z) const;
  /// Whether a voxel of the set lies in the 3 x 3 x 3 cube centred on (x, y, z).
  bool AnyWithinOne(int64_t x, int64_t y, int64_t z) const;

  size_t brick_count() const { return masks_.size(); }

 private:
  /// 21 bits per axis, offset to be non-negative: bricks within +-2^20 (voxels within +-2^22).
  static uint64_t BrickKey(int64_t bx, int64_t by, int64_t bz) {
    constexpr int64_t kOffset = int64_t{1} << 20;
    constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
    return (static_cast<uint64_t>(bx + kOffset) & kMask) << 42 |
           (static_cast<uint64_t>(by + kOffset) & kMask) << 21 |
           (static_cast<uint64_t>(bz + kOffset) & kMask);
  }
  /// The mask of brick (bx, by, bz) ANDed with the cube around (x, y, z), clipped to the brick.
  bool CubeHits(int64_t bx, int64_t by, int64_t bz, int64_t x, int64_t y, int64_t z) const;

  FlatKeyIndex bricks_;          ///< BrickKey -> brick number
  std::vector<uint64_t> masks_;  ///< by brick number; bit (z * 16 + y * 4 + x) of local voxels
};

}  // namespace ella::engine
