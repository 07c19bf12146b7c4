#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/perception/camera.h"

namespace ella::perception {

/// Which depth readings become points.
struct DepthConfig {
  double max_depth_m = 30.0;  ///< farther returns are dropped (the paper's depth bound)
  double min_depth_m = 0.05;  ///< nearer returns are sensor noise or the agent's own body
};

/// World points with their colours and the pixels they came from.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<uint8_t, 3>> colors;  ///< R, G, B; grey 128 when the frame has no RGB
  std::vector<uint32_t> pixels;                ///< row-major pixel index
};

/// Back-projects every pixel with a valid depth within the bounds. With `keep` (width x height
/// values), only pixels where keep[i] != 0 are used. INVALID_ARGUMENT for a bad frame or a
/// `keep` of the wrong size.
absl::StatusOr<PointCloud> BackProject(const RgbdFrame& frame, const DepthConfig& depth,
                                       const std::vector<uint8_t>* keep = nullptr);

/// One point per occupied voxel of the given size: the centroid of its points, their mean
/// colour, and the first pixel. Order follows the first point of each voxel.
PointCloud DownsampleToVoxels(const PointCloud& cloud, double voxel_size_m);

}  // namespace ella::perception
