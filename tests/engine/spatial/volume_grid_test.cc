// The in-memory occupancy of a place's voxel blocks, against a plain set of voxels.
#include "spatial/volume_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <tuple>

namespace ella::engine {
namespace {

using perception::BlockIndex;
using perception::VoxelSample;

TEST(VolumeGridTest, AgreesWithAVoxelSetAcrossBlocksAndColumns) {
  VolumeGrid grid(0.1);
  std::set<std::tuple<int32_t, int32_t, int32_t>> voxels;  // global voxel x, y, z
  std::mt19937 rng(3);
  // Negative and positive blocks, several z's per column, blocks marked again.
  for (int round = 0; round < 400; ++round) {
    const BlockIndex block{static_cast<int32_t>(rng() % 7) - 3, static_cast<int32_t>(rng() % 5) - 2,
                           static_cast<int32_t>(rng() % 4) - 1};
    std::vector<VoxelSample> samples;
    for (int i = 0; i < 6; ++i) samples.push_back({static_cast<uint16_t>(rng() % 512), 1, 0, 0, 0});
    std::vector<ColumnIndex> columns;
    grid.Mark(block, samples, &columns);
    for (const VoxelSample& s : samples) {
      const perception::VoxelCoord v = perception::VoxelAt(block, s.index);
      voxels.insert({v.x, v.y, v.z});
      EXPECT_TRUE(std::any_of(columns.begin(), columns.end(),
                              [&](const ColumnIndex& c) { return c.x == v.x && c.y == v.y; }));
    }
    EXPECT_TRUE(grid.HasBlock(block));
  }
  EXPECT_EQ(grid.voxel_count(), voxels.size());
  EXPECT_FALSE(grid.HasBlock({100, 0, 0}));
  for (int32_t x = -30; x < 34; ++x) {
    for (int32_t y = -20; y < 28; ++y) {
      std::vector<int32_t> zs;
      grid.ColumnVoxels(x, y, zs);
      std::sort(zs.begin(), zs.end());
      std::vector<int32_t> expected;
      for (const auto& [vx, vy, vz] : voxels) {
        if (vx == x && vy == y) expected.push_back(vz);
      }
      ASSERT_EQ(zs, expected) << x << "," << y;
    }
  }
}

}  // namespace
}  // namespace ella::engine
