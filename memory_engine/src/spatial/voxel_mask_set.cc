#include "spatial/voxel_mask_set.h"

#include <algorithm>

namespace ella::engine {
namespace {

constexpr int64_t kSide = 4;  // voxels per brick side; >> 2 and & 3 below

uint64_t Bit(int64_t x, int64_t y, int64_t z) {
  return uint64_t{1} << ((z & 3) * 16 + (y & 3) * 4 + (x & 3));
}

/// Local voxels with x in [lo, hi] (any y, z): the 4-bit row pattern repeated in every row.
uint64_t XRange(int64_t lo, int64_t hi) {
  const uint64_t row = (uint64_t{2} << hi) - (uint64_t{1} << lo);
  return row * 0x1111111111111111ull;
}
/// Local voxels with y in [lo, hi]: those rows of each 16-bit z slice.
uint64_t YRange(int64_t lo, int64_t hi) {
  const uint64_t slice = (uint64_t{1} << (4 * (hi + 1))) - (uint64_t{1} << (4 * lo));
  return slice * 0x0001000100010001ull;
}
/// Local voxels with z in [lo, hi]: those 16-bit slices.
uint64_t ZRange(int64_t lo, int64_t hi) {
  const uint64_t upto = hi == 3 ? ~uint64_t{0} : (uint64_t{1} << (16 * (hi + 1))) - 1;
  return upto & ~((uint64_t{1} << (16 * lo)) - 1);
}

}  // namespace

void VoxelMaskSet::Insert(int64_t x, int64_t y, int64_t z) {
  const auto [number, inserted] = bricks_.Insert(BrickKey(x >> 2, y >> 2, z >> 2));
  if (inserted) masks_.push_back(0);
  masks_[number] |= Bit(x, y, z);
}

bool VoxelMaskSet::Contains(int64_t x, int64_t y, int64_t z) const {
  const std::optional<uint32_t> number = bricks_.Find(BrickKey(x >> 2, y >> 2, z >> 2));
  return number && (masks_[*number] & Bit(x, y, z)) != 0;
}

bool VoxelMaskSet::CubeHits(int64_t bx, int64_t by, int64_t bz, int64_t x, int64_t y,
                            int64_t z) const {
  const std::optional<uint32_t> number = bricks_.Find(BrickKey(bx, by, bz));
  if (!number) return false;
  const auto local = [](int64_t c, int64_t b, int64_t d) {
    return std::clamp<int64_t>(c + d - b * kSide, 0, kSide - 1);
  };
  const uint64_t cube = XRange(local(x, bx, -1), local(x, bx, 1)) &
                        YRange(local(y, by, -1), local(y, by, 1)) &
                        ZRange(local(z, bz, -1), local(z, bz, 1));
  return (masks_[*number] & cube) != 0;
}

bool VoxelMaskSet::AnyWithinOne(int64_t x, int64_t y, int64_t z) const {
  // The voxel's own brick first: where an observation overlaps an object, it nearly always hits.
  const int64_t ox = x >> 2, oy = y >> 2, oz = z >> 2;
  if (CubeHits(ox, oy, oz, x, y, z)) return true;
  for (int64_t bz = (z - 1) >> 2; bz <= (z + 1) >> 2; ++bz) {
    for (int64_t by = (y - 1) >> 2; by <= (y + 1) >> 2; ++by) {
      for (int64_t bx = (x - 1) >> 2; bx <= (x + 1) >> 2; ++bx) {
        if ((bx != ox || by != oy || bz != oz) && CubeHits(bx, by, bz, x, y, z)) return true;
      }
    }
  }
  return false;
}

}  // namespace ella::engine
