#include "ella/perception/point_cloud.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "depth_pixels.h"
#include "ella/base/flat_key_index.h"
#include "ella/base/status_macros.h"

namespace ella::perception {

absl::StatusOr<PointCloud> BackProject(const RgbdFrame& frame, const DepthConfig& depth,
                                       const std::vector<uint8_t>* keep) {
  ASSIGN_OR_RETURN(PinholeCamera camera, PinholeCamera::FromFrame(frame));
  RETURN_IF_ERROR(CheckKeepMask(frame, keep));
  PointCloud cloud;
  ForEachDepthPixel(frame, camera, depth, keep,
                    [&](uint32_t pixel, const Eigen::Vector3d& world, const uint8_t* rgb) {
                      cloud.points.push_back(world.cast<float>());
                      cloud.colors.push_back({rgb[0], rgb[1], rgb[2]});
                      cloud.pixels.push_back(pixel);
                    });
  return cloud;
}

PointCloud DownsampleToVoxels(const PointCloud& cloud, double voxel_size_m) {
  struct Accumulator {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::array<uint32_t, 3> color{};
    uint32_t count = 0;
    uint32_t first_pixel = 0;
  };
  FlatKeyIndex slot_of(cloud.points.size() / 4);
  std::vector<Accumulator> voxels;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const std::optional<uint64_t> key =
        PackedVoxelKey(cloud.points[i].cast<double>(), voxel_size_m);
    if (!key) continue;
    const auto [slot, inserted] = slot_of.Insert(*key);
    if (inserted) voxels.push_back({.first_pixel = cloud.pixels[i]});
    Accumulator& a = voxels[slot];
    a.sum += cloud.points[i].cast<double>();
    for (int c = 0; c < 3; ++c) a.color[c] += cloud.colors[i][c];
    ++a.count;
  }
  PointCloud out;
  out.points.reserve(voxels.size());
  out.colors.reserve(voxels.size());
  out.pixels.reserve(voxels.size());
  for (const Accumulator& a : voxels) {
    out.points.push_back((a.sum / a.count).cast<float>());
    out.colors.push_back({static_cast<uint8_t>((a.color[0] + a.count / 2) / a.count),
                          static_cast<uint8_t>((a.color[1] + a.count / 2) / a.count),
                          static_cast<uint8_t>((a.color[2] + a.count / 2) / a.count)});
    out.pixels.push_back(a.first_pixel);
  }
  return out;
}

}  // namespace ella::perception
