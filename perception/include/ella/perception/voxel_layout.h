#pragma once

// The hashed voxel-block layout (voxblox-style) shared by perception, which produces voxel
// deltas, and the memory engine, which stores them: space is cut into voxels of one size per
// place, and voxels into cubic blocks of kBlockSide^3, addressed by integer block indices.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace ella::perception {

inline constexpr int32_t kBlockSide = 8;  ///< voxels per block side: 0.8 m blocks at 0.1 m
inline constexpr uint32_t kVoxelsPerBlock = kBlockSide * kBlockSide * kBlockSide;
/// Voxel coordinates are kept within +-2^20 per axis (105 km at 0.1 m) so that three of them
/// pack into 64 bits; points beyond are dropped.
inline constexpr int64_t kMaxVoxelCoord = (int64_t{1} << 20) - 1;

struct BlockIndex {
  int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const BlockIndex&, const BlockIndex&) = default;
  friend auto operator<=>(const BlockIndex&, const BlockIndex&) = default;
};

struct BlockIndexHash {
  size_t operator()(const BlockIndex& b) const {
    // Large primes as in voxblox's AnyIndexHash.
    return static_cast<size_t>(b.x) * 73856093u ^ static_cast<size_t>(b.y) * 19349669u ^
           static_cast<size_t>(b.z) * 83492791u;
  }
};

/// Integer coordinates of a voxel in the whole place.
struct VoxelCoord {
  int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelCoord&, const VoxelCoord&) = default;
};

inline int32_t FloorDiv(int32_t a, int32_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

inline BlockIndex BlockOf(const VoxelCoord& v) {
  return {FloorDiv(v.x, kBlockSide), FloorDiv(v.y, kBlockSide), FloorDiv(v.z, kBlockSide)};
}
/// Position of the voxel inside its block, x fastest: 0 .. kVoxelsPerBlock - 1.
inline uint16_t LocalIndex(const VoxelCoord& v) {
  const auto local = [](int32_t c) { return c - FloorDiv(c, kBlockSide) * kBlockSide; };
  return static_cast<uint16_t>((local(v.z) * kBlockSide + local(v.y)) * kBlockSide + local(v.x));
}
inline VoxelCoord VoxelAt(const BlockIndex& b, uint16_t local_index) {
  return {b.x * kBlockSide + local_index % kBlockSide,
          b.y * kBlockSide + (local_index / kBlockSide) % kBlockSide,
          b.z * kBlockSide + local_index / (kBlockSide * kBlockSide)};
}

/// One voxel's evidence: how many points fell in it and their mean colour.
struct VoxelSample {
  uint16_t index = 0;  ///< LocalIndex within the block
  uint32_t hits = 0;   ///< points (this frame's in a delta; all frames' when stored)
  uint8_t r = 0, g = 0, b = 0;
};

/// The voxels of one block that a frame observed, by ascending index.
struct BlockDelta {
  BlockIndex block;
  std::vector<VoxelSample> voxels;
};

/// What one frame adds to a place's volume grid: blocks by ascending index.
struct VoxelDelta {
  double voxel_size_m = 0.1;
  std::vector<BlockDelta> blocks;
  size_t voxel_count() const {
    size_t n = 0;
    for (const BlockDelta& b : blocks) n += b.voxels.size();
    return n;
  }
};

}  // namespace ella::perception
