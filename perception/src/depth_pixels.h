#pragma once

// The per-pixel back-projection loop shared by point clouds, volume integration and object
// candidates: one place decides which depth readings count and how a pixel becomes a point.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "ella/perception/camera.h"
#include "ella/perception/point_cloud.h"
#include "ella/perception/voxel_layout.h"

namespace ella::perception {

inline absl::Status CheckKeepMask(const RgbdFrame& frame, const std::vector<uint8_t>* keep) {
  const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
  if (keep != nullptr && keep->size() != pixels) {
    return absl::InvalidArgumentError(
        absl::StrCat("keep mask: expected ", pixels, " values, got ", keep->size()));
  }
  return absl::OkStatus();
}

/// Calls visit(pixel index, world point, rgb pointer) for every kept pixel whose depth is
/// finite and within the bounds, row by row. Frames without RGB report mid grey.
template <typename Visit>
void ForEachDepthPixel(const RgbdFrame& frame, const PinholeCamera& camera,
                       const DepthConfig& bounds, const std::vector<uint8_t>* keep, Visit&& visit) {
  static constexpr uint8_t kGrey[3] = {128, 128, 128};
  const Eigen::Matrix3d rotation = camera.camera_to_world().block<3, 3>(0, 0);
  const Eigen::Vector3d origin = camera.position();
  const double inv_focal = 1.0 / camera.focal();
  // world = origin + depth * (R * (xf, yf, 1)): the row part is computed once per row.
  std::vector<double> x_factor(frame.width);
  for (uint32_t u = 0; u < frame.width; ++u)
    x_factor[u] = (u + 0.5 - 0.5 * frame.width) * inv_focal;
  for (uint32_t v = 0; v < frame.height; ++v) {
    const double y_factor = (v + 0.5 - 0.5 * frame.height) * inv_focal;
    const Eigen::Vector3d row_ray = rotation.col(1) * y_factor + rotation.col(2);
    const size_t row = static_cast<size_t>(v) * frame.width;
    for (uint32_t u = 0; u < frame.width; ++u) {
      const size_t pixel = row + u;
      const float d = frame.depth[pixel];
      if (!(d >= bounds.min_depth_m && d <= bounds.max_depth_m)) continue;  // NaN fails too
      if (keep != nullptr && (*keep)[pixel] == 0) continue;
      const Eigen::Vector3d world = origin + d * (row_ray + rotation.col(0) * x_factor[u]);
      visit(static_cast<uint32_t>(pixel), world,
            frame.rgb.empty() ? kGrey : frame.rgb.data() + 3 * pixel);
    }
  }
}

/// The voxel holding a point, or nullopt beyond kMaxVoxelCoord.
inline std::optional<VoxelCoord> VoxelOfPoint(const Eigen::Vector3d& p, double voxel_size_m) {
  const double inv = 1.0 / voxel_size_m;
  const double x = std::floor(p.x() * inv), y = std::floor(p.y() * inv),
               z = std::floor(p.z() * inv);
  const double limit = static_cast<double>(kMaxVoxelCoord);
  if (!(std::abs(x) <= limit && std::abs(y) <= limit && std::abs(z) <= limit)) return std::nullopt;
  return VoxelCoord{static_cast<int32_t>(x), static_cast<int32_t>(y), static_cast<int32_t>(z)};
}

/// 21 bits per axis, offset to be non-negative; never 0, so 0 can mark empty hash slots.
inline uint64_t PackVoxel(const VoxelCoord& v) {
  constexpr int64_t kOffset = kMaxVoxelCoord + 1;
  return ((static_cast<uint64_t>(v.x + kOffset) << 42) |
          (static_cast<uint64_t>(v.y + kOffset) << 21) | static_cast<uint64_t>(v.z + kOffset)) +
         1;
}
inline VoxelCoord UnpackVoxel(uint64_t key) {
  constexpr int64_t kOffset = kMaxVoxelCoord + 1;
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  key -= 1;
  return {static_cast<int32_t>(static_cast<int64_t>(key >> 42) - kOffset),
          static_cast<int32_t>(static_cast<int64_t>((key >> 21) & kMask) - kOffset),
          static_cast<int32_t>(static_cast<int64_t>(key & kMask) - kOffset)};
}

inline std::optional<uint64_t> PackedVoxelKey(const Eigen::Vector3d& p, double voxel_size_m) {
  const std::optional<VoxelCoord> v = VoxelOfPoint(p, voxel_size_m);
  if (!v) return std::nullopt;
  return PackVoxel(*v);
}

}  // namespace ella::perception
