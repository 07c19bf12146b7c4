#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "ella/engine/spatial/spatial_types.h"
#include "spatial/occupancy_grid.h"

namespace ella::engine {

/// The region layer (paper section 4.1.1): a multi-source BFS from the building footprints over
/// the non-obstacle cells of a coarse grid gives each cell its nearest building; cells next to
/// a cell of another building are the Generalized Voronoi Diagram. Each GVD point p adds
/// 1/dist(p, s)^2 to the edge between its buildings s; unconnected pairs get weight zero (the
/// complete graph), and spectral clustering (normalised Laplacian, k-means on the first k
/// eigenvectors) splits the buildings into round(sqrt(|B|)) regions.
absl::StatusOr<RegionsResult> ComputeRegions(const OccupancyGrid& grid, const RegionConfig& config,
                                             std::vector<Building> buildings);

}  // namespace ella::engine
