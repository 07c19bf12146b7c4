// Where an agent can stand, on a raster of the town: a cell is free when an agent's body centred
// there touches no building and stays inside the town. Used to check generated towns (every
// entrance reachable on foot) and by the scripted agents to find their way.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry.h"
#include "town.h"

namespace ella::sim {

class WalkGrid {
 public:
  struct Config {
    double cell_m = 0.5;         ///< raster resolution
    double body_radius_m = 0.3;  ///< an agent's capsule radius, as in the world
  };

  WalkGrid(const Town& town, const Config& config);

  bool Free(Vec2 p) const;
  // Cells reachable on foot from `from` (4-connected), as a mask over the raster.
  std::vector<uint8_t> ReachableFrom(Vec2 from) const;
  bool Reachable(const std::vector<uint8_t>& mask, Vec2 p) const;
  // Shortest 8-connected path of cell centres from `from` to `to`, simplified to the corners
  // where it turns; empty if unreachable.
  std::vector<Vec2> Path(Vec2 from, Vec2 to) const;

  int side() const { return side_; }

 private:
  int Index(Vec2 p) const;  ///< -1 outside
  Vec2 Centre(int index) const;

  Config config_;
  int side_ = 0;
  std::vector<uint8_t> free_;
};

}  // namespace ella::sim
