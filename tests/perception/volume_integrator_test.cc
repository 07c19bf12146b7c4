#include "ella/perception/volume_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "synthetic_world.h"

namespace ella::perception {
namespace {

testing::SyntheticWorld TwoBoxes() {
  testing::SyntheticWorld w;
  w.boxes.push_back({{6, -3, 0}, {9, 1, 3}, {200, 40, 40}, 1});
  w.boxes.push_back({{5, 2, 0}, {6, 3, 1}, {40, 40, 200}, 2});
  return w;
}

RgbdFrame StreetView(const testing::SyntheticWorld& world, uint32_t side = 128) {
  return testing::RenderFrame(world, side, side, 90, testing::LookAt({0, 0, 1.5}, {10, 0, 0.5}));
}

TEST(PointCloudTest, PointsLieOnTheTrueSurfaces) {
  const testing::SyntheticWorld world = TwoBoxes();
  const RgbdFrame frame = StreetView(world);
  const PointCloud cloud = *BackProject(frame, DepthConfig{});
  ASSERT_GT(cloud.points.size(), 1000u);
  for (const Eigen::Vector3f& p : cloud.points) {
    ASSERT_LT(world.DistanceToSurface(p.cast<double>()), 1e-3) << p.transpose();
  }
}

TEST(VolumeIntegratorTest, VoxelsLandOnTheTrueSurfacesWithinOneVoxel) {
  const testing::SyntheticWorld world = TwoBoxes();
  const RgbdFrame frame = StreetView(world);
  for (double voxel : {0.1, 0.025}) {
    VolumeIntegrator::Config config;
    config.voxel_size_m = voxel;
    VolumeIntegrator integrator(config);
    const VoxelDelta delta = *integrator.Integrate(frame);
    EXPECT_EQ(delta.voxel_size_m, voxel);
    ASSERT_FALSE(delta.blocks.empty());
    size_t hits = 0;
    for (size_t i = 0; i < delta.blocks.size(); ++i) {
      if (i > 0) {
        ASSERT_LT(delta.blocks[i - 1].block, delta.blocks[i].block);
      }
      const std::vector<VoxelSample>& voxels = delta.blocks[i].voxels;
      for (size_t j = 1; j < voxels.size(); ++j) ASSERT_LT(voxels[j - 1].index, voxels[j].index);
      for (const VoxelSample& s : voxels) {
        const VoxelCoord c = VoxelAt(delta.blocks[i].block, s.index);
        const Eigen::Vector3d centre((c.x + 0.5) * voxel, (c.y + 0.5) * voxel, (c.z + 0.5) * voxel);
        ASSERT_LE(world.DistanceToSurface(centre), voxel) << centre.transpose();
        hits += s.hits;
      }
    }
    const PointCloud cloud = *BackProject(frame, DepthConfig{});
    EXPECT_EQ(hits, cloud.points.size());  // every point counted once
  }
}

TEST(VolumeIntegratorTest, VoxelsCarryTheSurfaceColour) {
  const testing::SyntheticWorld world = TwoBoxes();
  VolumeIntegrator integrator({});
  const VoxelDelta delta = *integrator.Integrate(StreetView(world));
  bool saw_red = false;
  for (const BlockDelta& b : delta.blocks) {
    for (const VoxelSample& s : b.voxels) {
      const VoxelCoord c = VoxelAt(b.block, s.index);
      if (c.x >= 59 && c.x <= 60 && c.y >= -29 && c.y < 9 && c.z >= 2 && c.z < 28) {
        EXPECT_EQ(s.r, 200);  // on the red box's front face, away from its edges
        saw_red = true;
      }
    }
  }
  EXPECT_TRUE(saw_red);
}

TEST(VolumeIntegratorTest, DepthBoundAndKeepMaskLeavePointsOut) {
  testing::SyntheticWorld open_ground;  // only the ground plane, up to the horizon
  const RgbdFrame frame = StreetView(open_ground);
  VolumeIntegrator::Config config;
  config.depth.max_depth_m = 10.0;
  VolumeIntegrator integrator(config);
  const Eigen::Vector3d eye(0, 0, 1.5);
  const Eigen::Vector3d forward = (Eigen::Vector3d(10, 0, 0.5) - eye).normalized();
  const VoxelDelta bounded = *integrator.Integrate(frame);
  ASSERT_FALSE(bounded.blocks.empty());
  for (const BlockDelta& b : bounded.blocks) {
    for (const VoxelSample& s : b.voxels) {
      const VoxelCoord c = VoxelAt(b.block, s.index);
      const Eigen::Vector3d centre((c.x + 0.5) * 0.1, (c.y + 0.5) * 0.1, (c.z + 0.5) * 0.1);
      ASSERT_LE((centre - eye).dot(forward), 10.0 + 0.1);  // z-depth bound, plus half a diagonal
    }
  }
  std::vector<uint8_t> keep(frame.depth.size(), 0);
  EXPECT_TRUE(integrator.Integrate(frame, &keep)->blocks.empty());
  keep.pop_back();
  EXPECT_EQ(integrator.Integrate(frame, &keep).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(VolumeIntegratorTest, RepeatedFramesGiveIdenticalDeltas) {
  const testing::SyntheticWorld world = TwoBoxes();
  VolumeIntegrator integrator({});
  const RgbdFrame frame = StreetView(world);
  const VoxelDelta a = *integrator.Integrate(frame);
  const VoxelDelta b = *integrator.Integrate(frame);  // the scratch table was left clean
  ASSERT_EQ(a.blocks.size(), b.blocks.size());
  EXPECT_EQ(a.voxel_count(), b.voxel_count());
}

TEST(VolumeIntegratorTest, BadFrameAndVoxelSizeAreRejected) {
  RgbdFrame frame = StreetView(TwoBoxes(), 16);
  frame.extrinsic(2, 3) = std::nan("");
  VolumeIntegrator integrator({});
  EXPECT_EQ(integrator.Integrate(frame).status().code(), absl::StatusCode::kInvalidArgument);
  VolumeIntegrator::Config zero_size;
  zero_size.voxel_size_m = 0.0;
  VolumeIntegrator zero(zero_size);
  EXPECT_EQ(zero.Integrate(StreetView(TwoBoxes(), 16)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ella::perception
