#pragma once

// A 600 m x 600 m town for the spatial benchmark: a lattice of buildings between streets, the
// paper's setting at its scale, rendered into posed RGB-D frames by ray casting (a DDA walk over
// the lattice keeps it fast enough to render hours of 1 FPS frames).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ella/perception/camera.h"

namespace ella::tools::bench {

struct StreetTownConfig {
  double size_m = 600.0;   ///< the town is [0, size] x [0, size]
  double period_m = 60.0;  ///< street centre lines every period (x = k * period, y = k * period)
  double street_m = 20.0;  ///< street width; buildings fill the rest of each lattice cell
  double min_height_m = 6.0, max_height_m = 24.0;
};

class StreetTown {
 public:
  explicit StreetTown(const StreetTownConfig& config) : config_(config) {}

  /// A frame from `eye` looking towards `target`; rays stop at max_range_m (depth 0 beyond).
  perception::RgbdFrame Render(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               uint32_t side, double fov_deg, double max_range_m) const;

  /// The street lattice walked end to end: every east-west street, then every north-south one,
  /// as corner points along the street centre lines.
  std::vector<Eigen::Vector2d> Tour() const;

  /// Footprint of the building in lattice cell (i, j): min x, min y, max x, max y.
  std::array<double, 4> Footprint(int i, int j) const;
  int cells() const { return static_cast<int>(config_.size_m / config_.period_m); }

 private:
  double Height(int i, int j) const;
  StreetTownConfig config_;
};

}  // namespace ella::tools::bench
