// The object layer's voxel sets, against a plain set of voxels.
#include "spatial/voxel_mask_set.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

namespace ella::engine {
namespace {

TEST(VoxelMaskSetTest, AgreesWithAPlainSetAcrossBrickBorders) {
  std::mt19937 rng(11);
  for (int round = 0; round < 4; ++round) {
    VoxelMaskSet set(round);  // grows from any expected size
    std::set<std::tuple<int64_t, int64_t, int64_t>> reference;
    // Sparse to dense, around zero so that negative bricks and brick borders are crossed.
    const int count = 20 + round * 150;
    for (int i = 0; i < count; ++i) {
      const int64_t x = static_cast<int64_t>(rng() % 23) - 11;
      const int64_t y = static_cast<int64_t>(rng() % 19) - 9;
      const int64_t z = static_cast<int64_t>(rng() % 13) - 6;
      set.Insert(x, y, z);
      reference.insert({x, y, z});
    }
    for (int64_t x = -14; x <= 14; ++x) {
      for (int64_t y = -12; y <= 12; ++y) {
        for (int64_t z = -9; z <= 9; ++z) {
          ASSERT_EQ(set.Contains(x, y, z), reference.contains({x, y, z}))
              << x << "," << y << "," << z;
          bool near = false;
          for (int64_t dx = -1; dx <= 1; ++dx) {
            for (int64_t dy = -1; dy <= 1; ++dy) {
              for (int64_t dz = -1; dz <= 1; ++dz)
                near |= reference.contains({x + dx, y + dy, z + dz});
            }
          }
          ASSERT_EQ(set.AnyWithinOne(x, y, z), near) << x << "," << y << "," << z;
        }
      }
    }
  }
}

TEST(VoxelMaskSetTest, FarCoordinatesStayApart) {
  VoxelMaskSet set;
  set.Insert(1000000, -2000000, 3);
  EXPECT_TRUE(set.Contains(1000000, -2000000, 3));
  EXPECT_TRUE(set.AnyWithinOne(1000001, -1999999, 2));
  EXPECT_FALSE(set.AnyWithinOne(1000002, -2000000, 3));
  EXPECT_FALSE(set.Contains(0, 0, 3));
  EXPECT_EQ(set.brick_count(), 1u);
}

}  // namespace
}  // namespace ella::engine
