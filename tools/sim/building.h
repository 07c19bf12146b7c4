// One building of a town: what the renderer, the collision checks and the building grid need,
// apart from the rest of the town file (town.h) so that the grid does not depend on the town.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "geometry.h"

namespace ella::sim {

using Rgb = std::array<uint8_t, 3>;

struct Building {
  std::string name;
  Rect footprint;
  double height_m = 10;
  int facade = 0;  ///< window pattern 0..3, so buildings look different in RGB
  Rgb colour{200, 200, 200};
  Vec2 entrance;   ///< outside the footprint, in front of the door, on the street side
  int place = -1;  ///< index into Town::places, -1: no public place inside
};

}  // namespace ella::sim
