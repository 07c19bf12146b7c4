#pragma once

#include "absl/status/statusor.h"
#include "ella/engine/spatial/spatial_types.h"
#include "spatial/occupancy_grid.h"

namespace ella::engine {

/// A* on one place's occupancy map as the paper's appendix describes it: known free cells weigh
/// free_cost, unknown cells unknown_cost, obstacles cannot be entered, and a cell d cells from
/// the nearest obstacle weighs obstacle_penalty / d more. The goal is a region; the previous
/// path is returned again (its remainder from the point nearest the start) unless it now
/// crosses an obstacle. Searches a window around start and goal first, then one that also
/// covers the whole known map. RESOURCE_EXHAUSTED when the window exceeds max_window_cells.
absl::StatusOr<PathResult> PlanPath(const OccupancyGrid& grid, const PlannerConfig& config,
                                    const PathQuery& query);

}  // namespace ella::engine
