// Buildings hashed into a uniform 2D grid, so collision checks and camera rays look only at the
// few buildings near them instead of every building in the town.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "building.h"
#include "geometry.h"

namespace ella::sim {

class BuildingGrid {
 public:
  /// Buildings of a square town `size_m` on a side, in cells of `cell_m`.
  BuildingGrid(const std::vector<Building>& buildings, double size_m, double cell_m)
      : cell_m_(cell_m) {
    side_ = std::max(1, static_cast<int>(std::ceil(size_m / cell_m_)));
    cells_.resize(static_cast<size_t>(side_) * side_);
    max_height_.assign(cells_.size(), 0);
    for (size_t i = 0; i < buildings.size(); ++i) {
      const Rect& r = buildings[i].footprint;
      for (int y = Clamp(r.min.y); y <= Clamp(r.max.y); ++y)
        for (int x = Clamp(r.min.x); x <= Clamp(r.max.x); ++x) {
          const size_t cell = static_cast<size_t>(y) * side_ + x;
          cells_[cell].push_back(static_cast<int>(i));
          max_height_[cell] = std::max(max_height_[cell], buildings[i].height_m);
        }
    }
  }

  double cell_m() const { return cell_m_; }
  int side() const { return side_; }
  // Buildings overlapping cell (x, y); both must be in [0, side).
  const std::vector<int>& At(int x, int y) const {
    return cells_[static_cast<size_t>(y) * side_ + x];
  }
  // The tallest building overlapping cell (x, y); 0 if none. Rays above it skip the cell.
  double MaxHeight(int x, int y) const { return max_height_[static_cast<size_t>(y) * side_ + x]; }
  int Clamp(double coordinate) const {
    return std::clamp(static_cast<int>(std::floor(coordinate / cell_m_)), 0, side_ - 1);
  }

  // Calls visit(building) for each building whose cell is within `radius` of p (may repeat).
  template <typename F>
  void ForEachNear(Vec2 p, double radius, F visit) const {
    for (int y = Clamp(p.y - radius); y <= Clamp(p.y + radius); ++y)
      for (int x = Clamp(p.x - radius); x <= Clamp(p.x + radius); ++x)
        for (int b : At(x, y)) visit(b);
  }

 private:
  double cell_m_;
  int side_ = 1;
  std::vector<std::vector<int>> cells_;
  std::vector<double> max_height_;
};

}  // namespace ella::sim
