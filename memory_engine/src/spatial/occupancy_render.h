#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/spatial/spatial_types.h"

namespace ella::engine {

/// A PNG of an occupancy window coloured like the paper's coverage figure: explored (free)
/// cells red, obstacles and building footprints white, unknown black, the path green; north
/// (+y) up, one pixel per window cell, a scale bar in the lower left. Unknown gaps of up to
/// eight cells between explored cells (the camera's sampling of far ground) are drawn explored.
absl::StatusOr<std::string> RenderOccupancyPng(const OccupancyWindow& window,
                                               const std::vector<Vec3>& path,
                                               const std::vector<Building>& buildings);

}  // namespace ella::engine
