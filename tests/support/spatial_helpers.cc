#include "spatial_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace ella::testing {

void ObserveWorld(engine::Engine& engine, const std::string& agent, const SyntheticWorld& world,
                  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& views,
                  uint32_t side, double voxel_size_m) {
  perception::VolumeIntegrator::Config config;
  config.voxel_size_m = voxel_size_m;
  perception::VolumeIntegrator integrator(config);
  for (const auto& [eye, target] : views) {
    const perception::RgbdFrame frame = RenderFrame(world, side, side, 90, LookAt(eye, target));
    absl::StatusOr<perception::VoxelDelta> delta = integrator.Integrate(frame);
    ASSERT_TRUE(delta.ok()) << delta.status();
    absl::StatusOr<engine::IntegrateStats> stats =
        engine.spatial().IntegrateVoxels(agent, "", *delta);
    ASSERT_TRUE(stats.ok()) << stats.status();
  }
}

std::vector<engine::ObjectObservation> ObserveObjects(const SyntheticWorld& world,
                                                      const Eigen::Vector3d& eye,
                                                      const Eigen::Vector3d& target,
                                                      const std::map<uint32_t, std::string>& tags) {
  perception::LabelledMasks masks;
  const perception::RgbdFrame frame =
      RenderFrame(world, 200, 150, 80, LookAt(eye, target), &masks.labels);
  masks.tags = tags;
  absl::StatusOr<std::vector<perception::ObjectCandidate>> candidates =
      perception::ExtractObjectCandidates(frame, masks, {});
  EXPECT_TRUE(candidates.ok()) << candidates.status();
  std::vector<engine::ObjectObservation> out;
  for (const perception::ObjectCandidate& c : *candidates) {
    engine::ObjectObservation o;
    o.tag = c.tag;
    for (const Eigen::Vector3f& p : c.points) o.points.push_back({p.x(), p.y(), p.z()});
    o.feature = c.feature;
    out.push_back(std::move(o));
  }
  return out;
}

perception::VoxelDelta ColumnsDelta(double x0, double y0, double x1, double y1, double height_m) {
  std::map<perception::BlockIndex, std::vector<perception::VoxelSample>> blocks;
  const auto vx0 = static_cast<int32_t>(std::lround(x0 * 10)),
             vx1 = static_cast<int32_t>(std::lround(x1 * 10));
  const auto vy0 = static_cast<int32_t>(std::lround(y0 * 10)),
             vy1 = static_cast<int32_t>(std::lround(y1 * 10));
  const int32_t top = height_m > 0 ? static_cast<int32_t>(std::lround(height_m * 10)) : 0;
  for (int32_t x = vx0; x < vx1; ++x) {
    for (int32_t y = vy0; y < vy1; ++y) {
      for (int32_t z = top > 0 ? 0 : -1; z < std::max(top, 0); ++z) {
        const perception::VoxelCoord v{x, y, z};
        blocks[perception::BlockOf(v)].push_back({perception::LocalIndex(v), 1, 128, 128, 128});
      }
    }
  }
  perception::VoxelDelta delta;
  delta.voxel_size_m = 0.1;
  for (auto& [block, voxels] : blocks) {
    std::sort(voxels.begin(), voxels.end(),
              [](const auto& a, const auto& b) { return a.index < b.index; });
    delta.blocks.push_back({block, std::move(voxels)});
  }
  return delta;
}

}  // namespace ella::testing
