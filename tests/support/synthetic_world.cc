#include "synthetic_world.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ella::testing {
namespace {

/// Ray parameter of the entry into a box (slab test), or infinity.
double HitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SyntheticBox& box) {
  double t_near = 0.0, t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < box.min[a] || o[a] > box.max[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (box.min[a] - o[a]) / d[a], t1 = (box.max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  return t_near <= t_far && t_near > 0.0 ? t_near : std::numeric_limits<double>::infinity();
}

}  // namespace

double SyntheticWorld::DistanceToSurface(const Eigen::Vector3d& p) const {
  double best = has_ground ? std::abs(p.z()) : std::numeric_limits<double>::infinity();
  for (const SyntheticBox& b : boxes) {
    // Distance to the box surface: outside, to the box; inside, to the nearest face.
    const Eigen::Vector3d outside = (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0);
    double d = outside.norm();
    if (d == 0.0) {
      d = std::min({p.x() - b.min.x(), b.max.x() - p.x(), p.y() - b.min.y(), b.max.y() - p.y(),
                    p.z() - b.min.z(), b.max.z() - p.z()});
    }
    best = std::min(best, d);
  }
  return best;
}

Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.block<3, 1>(0, 0) = right;
  pose.block<3, 1>(0, 1) = down;
  pose.block<3, 1>(0, 2) = forward;
  pose.block<3, 1>(0, 3) = eye;
  return pose;
}

perception::RgbdFrame RenderFrame(const SyntheticWorld& world, uint32_t width, uint32_t height,
                                  double fov_deg, const Eigen::Matrix4d& camera_to_world,
                                  std::vector<uint32_t>* labels) {
  perception::RgbdFrame frame;
  frame.width = width;
  frame.height = height;
  frame.fov_deg = fov_deg;
  frame.extrinsic = camera_to_world;
  frame.depth.assign(static_cast<size_t>(width) * height, 0.0f);
  frame.rgb.assign(static_cast<size_t>(width) * height * 3, 0);
  if (labels != nullptr) labels->assign(static_cast<size_t>(width) * height, 0);
  const double focal = 0.5 * height / std::tan(0.5 * fov_deg * M_PI / 180.0);
  const Eigen::Matrix3d rotation = camera_to_world.block<3, 3>(0, 0);
  const Eigen::Vector3d origin = camera_to_world.block<3, 1>(0, 3);
  for (uint32_t v = 0; v < height; ++v) {
    for (uint32_t u = 0; u < width; ++u) {
      // With the camera-frame direction's z at 1, the ray parameter is the z-depth.
      const Eigen::Vector3d dir = rotation * Eigen::Vector3d((u + 0.5 - 0.5 * width) / focal,
                                                             (v + 0.5 - 0.5 * height) / focal, 1.0);
      double best = std::numeric_limits<double>::infinity();
      const std::array<uint8_t, 3>* color = &world.ground_color;
      uint32_t label = 0;
      if (world.has_ground && dir.z() < 0.0) best = -origin.z() / dir.z();
      for (const SyntheticBox& box : world.boxes) {
        const double t = HitBox(origin, dir, box);
        if (t < best) best = t, color = &box.color, label = box.label;
      }
      if (!std::isfinite(best)) continue;
      const size_t pixel = static_cast<size_t>(v) * width + u;
      frame.depth[pixel] = static_cast<float>(best);
      std::copy(color->begin(), color->end(), frame.rgb.begin() + 3 * pixel);
      if (labels != nullptr) (*labels)[pixel] = label;
    }
  }
  return frame;
}

}  // namespace ella::testing
