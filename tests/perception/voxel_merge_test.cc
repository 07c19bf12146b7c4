#include "ella/perception/voxel_merge.h"

#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "ella/perception/volume_integrator.h"
#include "synthetic_world.h"

namespace ella::perception {
namespace {

using VoxelKey = std::tuple<int32_t, int32_t, int32_t>;

/// Every voxel's total hits and the hit-weighted colour sums over a sequence of deltas.
struct Totals {
  std::map<VoxelKey, uint64_t> hits;
  std::map<VoxelKey, uint64_t> red;
};

void Add(const VoxelDelta& delta, Totals& totals) {
  for (const BlockDelta& b : delta.blocks) {
    for (const VoxelSample& s : b.voxels) {
      const VoxelCoord v = VoxelAt(b.block, s.index);
      totals.hits[{v.x, v.y, v.z}] += s.hits;
      totals.red[{v.x, v.y, v.z}] += uint64_t{s.r} * s.hits;
    }
  }
}

std::vector<VoxelDelta> WalkingFrames() {
  testing::SyntheticWorld world;
  world.boxes.push_back({{6, -3, 0}, {9, 1, 3}, {200, 40, 40}, 1});
  world.boxes.push_back({{5, 2, 0}, {6, 3, 1}, {40, 40, 200}, 2});
  world.boxes.push_back({{-1, -6, 0}, {12, -5, 2}, {40, 200, 40}, 3});
  VolumeIntegrator integrator({});
  std::vector<VoxelDelta> frames;
  for (int i = 0; i < 6; ++i) {
    const double x = 0.7 * i;  // a walker's steps: consecutive frames overlap
    const RgbdFrame frame = testing::RenderFrame(
        world, 96, 96, 90, testing::LookAt({x, 0, 1.5}, {x + 10, 0.5 * i - 1, 0.5}));
    frames.push_back(*integrator.Integrate(frame));
  }
  return frames;
}

TEST(VoxelMergeTest, SummedFramesHoldEveryVoxelsTotalHitsInBlockOrder) {
  const std::vector<VoxelDelta> frames = WalkingFrames();
  Totals expected;
  VoxelDelta total;
  size_t frame_blocks = 0;
  for (const VoxelDelta& f : frames) {
    Add(f, expected);
    MergeVoxelDelta(total, f);
    frame_blocks += f.blocks.size();
  }
  Totals merged;
  Add(total, merged);
  EXPECT_EQ(merged.hits, expected.hits);
  // Consecutive frames share blocks: the batch holds fewer than the frames together.
  EXPECT_LT(total.blocks.size(), frame_blocks);
  for (size_t i = 0; i < total.blocks.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(total.blocks[i - 1].block, total.blocks[i].block);
    }
    const std::vector<VoxelSample>& v = total.blocks[i].voxels;
    for (size_t j = 1; j < v.size(); ++j) EXPECT_LT(v[j - 1].index, v[j].index);
  }
  // Colours are hit-weighted means, each within rounding of the exact mean.
  for (const BlockDelta& b : total.blocks) {
    for (const VoxelSample& s : b.voxels) {
      const VoxelCoord c = VoxelAt(b.block, s.index);
      const VoxelKey key{c.x, c.y, c.z};
      const double mean = static_cast<double>(expected.red[key]) / expected.hits[key];
      EXPECT_NEAR(s.r, mean, static_cast<double>(frames.size())) << s.index;
    }
  }
}

TEST(VoxelMergeTest, SamplesAddHitsWeighColoursAndCountNewVoxels) {
  std::vector<VoxelSample> stored = {{3, 1, 0, 0, 0}, {9, 3, 100, 100, 100}};
  const std::vector<VoxelSample> delta = {{1, 2, 10, 20, 30}, {9, 1, 200, 0, 40}};
  EXPECT_EQ(MergeVoxelSamples(stored, delta), 1u);
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(stored[0].index, 1);
  EXPECT_EQ(stored[1].index, 3);
  EXPECT_EQ(stored[2].index, 9);
  EXPECT_EQ(stored[2].hits, 4u);
  EXPECT_EQ(stored[2].r, 125);  // (3 * 100 + 200) / 4
  EXPECT_EQ(stored[2].g, 75);
  EXPECT_EQ(stored[2].b, 85);
  std::vector<VoxelSample> saturated = {{0, 65000, 0, 0, 0}};
  MergeVoxelSamples(saturated, {{0, 1000, 0, 0, 0}});
  EXPECT_EQ(saturated[0].hits, 65535u);
}

}  // namespace
}  // namespace ella::perception
