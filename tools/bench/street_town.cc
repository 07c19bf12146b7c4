#include "street_town.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ella::tools::bench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Entry parameter of a ray into a box (slab test), or infinity.
double HitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return kInf;
      continue;
    }
    double near = (lo[a] - o[a]) / d[a], far = (hi[a] - o[a]) / d[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
    if (t0 > t1) return kInf;
  }
  return t0 > 0 ? t0 : kInf;
}

}  // namespace

double StreetTown::Height(int i, int j) const {
  const uint32_t h = static_cast<uint32_t>(i * 73856093 ^ j * 19349669) % 1000u;
  return config_.min_height_m + (config_.max_height_m - config_.min_height_m) * h / 1000.0;
}

std::array<double, 4> StreetTown::Footprint(int i, int j) const {
  const double half = config_.street_m / 2;
  return {i * config_.period_m + half, j * config_.period_m + half,
          (i + 1) * config_.period_m - half, (j + 1) * config_.period_m - half};
}

perception::RgbdFrame StreetTown::Render(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                         uint32_t side, double fov_deg, double max_range_m) const {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  perception::RgbdFrame frame;
  frame.width = frame.height = side;
  frame.fov_deg = fov_deg;
  frame.extrinsic.block<3, 1>(0, 0) = right;
  frame.extrinsic.block<3, 1>(0, 1) = down;
  frame.extrinsic.block<3, 1>(0, 2) = forward;
  frame.extrinsic.block<3, 1>(0, 3) = eye;
  frame.depth.assign(static_cast<size_t>(side) * side, 0.0f);
  frame.rgb.assign(static_cast<size_t>(side) * side * 3, 0);
  const double focal = 0.5 * side / std::tan(0.5 * fov_deg * M_PI / 180.0);
  const double p = config_.period_m;
  const int n = cells();
  for (uint32_t v = 0; v < side; ++v) {
    for (uint32_t u = 0; u < side; ++u) {
      const Eigen::Vector3d d = right * ((u + 0.5 - 0.5 * side) / focal) +
                                down * ((v + 0.5 - 0.5 * side) / focal) + forward;
      // d's component along the optical axis is 1: the ray parameter is the z-depth.
      double best = d.z() < 0 ? -eye.z() / d.z() : kInf;
      const double limit = std::min(best, max_range_m);
      uint8_t shade = 90;
      // Visit the lattice cells the ray crosses up to `limit` (a 2-D DDA).
      int i = static_cast<int>(std::floor(eye.x() / p)),
          j = static_cast<int>(std::floor(eye.y() / p));
      const int step_i = d.x() > 0 ? 1 : -1, step_j = d.y() > 0 ? 1 : -1;
      double next_x = std::abs(d.x()) > 1e-12 ? ((i + (step_i > 0)) * p - eye.x()) / d.x() : kInf;
      double next_y = std::abs(d.y()) > 1e-12 ? ((j + (step_j > 0)) * p - eye.y()) / d.y() : kInf;
      const double dt_x = std::abs(d.x()) > 1e-12 ? p / std::abs(d.x()) : kInf;
      const double dt_y = std::abs(d.y()) > 1e-12 ? p / std::abs(d.y()) : kInf;
      double entered = 0.0;
      while (entered <= limit) {
        if (i >= 0 && j >= 0 && i < n && j < n) {
          const std::array<double, 4> f = Footprint(i, j);
          const double t = HitBox(eye, d, {f[0], f[1], 0.0}, {f[2], f[3], Height(i, j)});
          if (t < best) {
            best = t;
            shade = static_cast<uint8_t>(120 + (i * 7 + j * 13) % 120);
            break;
          }
        }
        if (next_x < next_y) {
          entered = next_x, next_x += dt_x, i += step_i;
        } else {
          entered = next_y, next_y += dt_y, j += step_j;
        }
      }
      if (!(best <= max_range_m)) continue;
      const size_t pixel = static_cast<size_t>(v) * side + u;
      frame.depth[pixel] = static_cast<float>(best);
      frame.rgb[3 * pixel] = shade;
      frame.rgb[3 * pixel + 1] = static_cast<uint8_t>(shade / 2);
      frame.rgb[3 * pixel + 2] = static_cast<uint8_t>(255 - shade);
    }
  }
  return frame;
}

std::vector<Eigen::Vector2d> StreetTown::Tour() const {
  std::vector<Eigen::Vector2d> points;
  const int n = cells();
  const double p = config_.period_m, s = config_.size_m;
  for (int k = 0; k <= n; ++k) {  // east-west streets, alternating direction
    const double y = k * p;
    points.push_back({k % 2 == 0 ? 0.0 : s, y});
    points.push_back({k % 2 == 0 ? s : 0.0, y});
  }
  const bool at_east = n % 2 == 0;  // where the last east-west street ended
  for (int k = 0; k <= n; ++k) {    // north-south streets, starting at the end of the last one
    const double x = at_east ? s - k * p : k * p;
    points.push_back({x, k % 2 == 0 ? s : 0.0});
    points.push_back({x, k % 2 == 0 ? 0.0 : s});
  }
  return points;
}

}  // namespace ella::tools::bench
