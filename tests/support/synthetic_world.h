#pragma once

// A synthetic town for perception and spatial tests: axis-aligned boxes on the ground plane
// z = 0, rendered into posed RGB-D frames by exact ray casting.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "ella/perception/camera.h"

namespace ella::testing {

struct SyntheticBox {
  Eigen::Vector3d min, max;
  std::array<uint8_t, 3> color{200, 60, 40};
  uint32_t label = 1;  ///< segmentation label; the ground is 0
};

struct SyntheticWorld {
  std::vector<SyntheticBox> boxes;
  std::array<uint8_t, 3> ground_color{90, 90, 90};
  bool has_ground = true;

  /// Distance from a point to the nearest surface (ground or box face).
  double DistanceToSurface(const Eigen::Vector3d& p) const;
};

/// Camera-to-world pose in OpenCV axes looking from `eye` towards `target`, world z up.
Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Renders the world; depth is z-depth, 0 where a ray hits nothing. Labels per pixel when given.
perception::RgbdFrame RenderFrame(const SyntheticWorld& world, uint32_t width, uint32_t height,
                                  double fov_deg, const Eigen::Matrix4d& camera_to_world,
                                  std::vector<uint32_t>* labels = nullptr);

}  // namespace ella::testing
