#include "spatial/region_layer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"

namespace ella::engine {
namespace {

/// k-means on the rows of u, seeded deterministically by farthest-point selection.
std::vector<int> KMeans(const Eigen::MatrixXd& u, int k) {
  const int n = static_cast<int>(u.rows());
  std::vector<int> seeds = {0};
  while (static_cast<int>(seeds.size()) < k) {
    int far = 0;
    double far_d = -1;
    for (int i = 0; i < n; ++i) {
      double d = std::numeric_limits<double>::infinity();
      for (int s : seeds) d = std::min(d, (u.row(i) - u.row(s)).squaredNorm());
      if (d > far_d) far_d = d, far = i;
    }
    seeds.push_back(far);
  }
  Eigen::MatrixXd centres(k, u.cols());
  for (int c = 0; c < k; ++c) centres.row(c) = u.row(seeds[static_cast<size_t>(c)]);
  std::vector<int> label(static_cast<size_t>(n), -1);
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool moved = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      for (int c = 1; c < k; ++c) {
        if ((u.row(i) - centres.row(c)).squaredNorm() <
            (u.row(i) - centres.row(best)).squaredNorm()) {
          best = c;
        }
      }
      if (label[static_cast<size_t>(i)] != best) label[static_cast<size_t>(i)] = best, moved = true;
    }
    if (!moved) break;
    for (int c = 0; c < k; ++c) {
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(u.cols());
      int count = 0;
      for (int i = 0; i < n; ++i) {
        if (label[static_cast<size_t>(i)] == c) sum += u.row(i), ++count;
      }
      if (count > 0) centres.row(c) = sum / count;
    }
  }
  return label;
}

/// The coarse grid the regions are computed on: the buildings' bounding box plus a margin, in
/// cells of grid_cell_m, each covering fine x fine occupancy cells.
struct CoarseGrid {
  double x0 = 0.0, y0 = 0.0, cell_m = 0.0;
  int64_t w = 0, h = 0, fine = 0;

  size_t cells() const { return static_cast<size_t>(w * h); }
  size_t Index(int64_t cx, int64_t cy) const { return static_cast<size_t>(cy * w + cx); }
  bool Contains(int64_t cx, int64_t cy) const { return cx >= 0 && cy >= 0 && cx < w && cy < h; }
};

constexpr int64_t kStepX[4] = {1, -1, 0, 0}, kStepY[4] = {0, 0, 1, -1};  ///< 4-connected

/// RESOURCE_EXHAUSTED when the buildings span more than the region grid allows.
absl::StatusOr<CoarseGrid> PlanCoarseGrid(const OccupancyGrid& grid, const RegionConfig& config,
                                          const std::vector<Building>& buildings) {
  Rect2 box = buildings.front().footprint;
  for (const Building& b : buildings) {
    box = {std::min(box.min_x, b.footprint.min_x), std::min(box.min_y, b.footprint.min_y),
           std::max(box.max_x, b.footprint.max_x), std::max(box.max_y, b.footprint.max_y)};
  }
  CoarseGrid c;
  c.cell_m = config.grid_cell_m;
  c.x0 = box.min_x - config.margin_m;
  c.y0 = box.min_y - config.margin_m;
  c.w = static_cast<int64_t>(std::ceil((box.max_x + config.margin_m - c.x0) / c.cell_m));
  c.h = static_cast<int64_t>(std::ceil((box.max_y + config.margin_m - c.y0) / c.cell_m));
  c.fine = static_cast<int64_t>(std::ceil(c.cell_m / grid.cell_size_m()));
  if (static_cast<uint64_t>(c.w * c.fine) * static_cast<uint64_t>(c.h * c.fine) >
      config.max_grid_cells) {
    return absl::ResourceExhaustedError(absl::StrCat("the buildings span ", c.w * c.cell_m, " m x ",
                                                     c.h * c.cell_m,
                                                     " m, more than the region grid allows"));
  }
  return c;
}

/// A coarse cell is blocked when any of its occupancy cells is an obstacle, so that walls one
/// cell thick still separate.
std::vector<uint8_t> BlockedCells(const OccupancyGrid& grid, const CoarseGrid& c) {
  std::vector<CellState> states;
  grid.CopyWindow(grid.CellOf(c.x0, c.y0), static_cast<uint32_t>(c.w * c.fine),
                  static_cast<uint32_t>(c.h * c.fine), states, nullptr);
  std::vector<uint8_t> blocked(c.cells(), 0);
  for (int64_t cy = 0; cy < c.h; ++cy) {
    for (int64_t cx = 0; cx < c.w; ++cx) {
      bool obstacle = false;
      for (int64_t fy = cy * c.fine; fy < (cy + 1) * c.fine && !obstacle; ++fy) {
        for (int64_t fx = cx * c.fine; fx < (cx + 1) * c.fine && !obstacle; ++fx) {
          obstacle = states[static_cast<size_t>(fy * c.w * c.fine + fx)] == CellState::kObstacle;
        }
      }
      blocked[c.Index(cx, cy)] = obstacle;
    }
  }
  return blocked;
}

/// Each free cell's nearest building (by 4-connected steps around obstacles) and its distance
/// in cells; -1 where no building reaches.
struct Territories {
  std::vector<int32_t> label, distance;
};

/// Multi-source breadth-first search from the footprints, each seeding one coarse cell wider to
/// clear its own walls.
Territories GrowTerritories(const CoarseGrid& c, const std::vector<uint8_t>& blocked,
                            const std::vector<Building>& buildings) {
  Territories t{std::vector<int32_t>(c.cells(), -1), std::vector<int32_t>(c.cells(), -1)};
  std::deque<size_t> queue;
  const auto coarse = [&](double metres, double origin, int64_t side, int64_t widen) {
    return std::clamp<int64_t>(static_cast<int64_t>((metres - origin) / c.cell_m) + widen, 0,
                               side - 1);
  };
  for (size_t b = 0; b < buildings.size(); ++b) {
    const Rect2& f = buildings[b].footprint;
    for (int64_t cy = coarse(f.min_y, c.y0, c.h, -1); cy <= coarse(f.max_y, c.y0, c.h, 1); ++cy) {
      for (int64_t cx = coarse(f.min_x, c.x0, c.w, -1); cx <= coarse(f.max_x, c.x0, c.w, 1); ++cx) {
        const size_t i = c.Index(cx, cy);
        if (t.label[i] >= 0) continue;
        t.label[i] = static_cast<int32_t>(b);
        t.distance[i] = 0;
        queue.push_back(i);
      }
    }
  }
  while (!queue.empty()) {
    const size_t i = queue.front();
    queue.pop_front();
    const int64_t cx = static_cast<int64_t>(i) % c.w, cy = static_cast<int64_t>(i) / c.w;
    for (int d = 0; d < 4; ++d) {
      const int64_t nx = cx + kStepX[d], ny = cy + kStepY[d];
      if (!c.Contains(nx, ny)) continue;
      const size_t j = c.Index(nx, ny);
      if (t.label[j] >= 0 || blocked[j]) continue;
      t.label[j] = t.label[i];
      t.distance[j] = t.distance[i] + 1;
      queue.push_back(j);
    }
  }
  return t;
}

/// The weighted building graph from the generalised Voronoi diagram: two buildings whose
/// territories touch are linked by 1 / distance^2 summed along the border. Counts the border
/// (GVD) cells in `gvd_points`.
Eigen::MatrixXd BorderWeights(const CoarseGrid& c, const Territories& t, Eigen::Index buildings,
                              uint64_t& gvd_points) {
  Eigen::MatrixXd weight = Eigen::MatrixXd::Zero(buildings, buildings);
  for (int64_t cy = 0; cy < c.h; ++cy) {
    for (int64_t cx = 0; cx < c.w; ++cx) {
      const size_t i = c.Index(cx, cy);
      if (t.label[i] < 0 || t.distance[i] == 0) continue;
      bool on_gvd = false;
      for (int d = 0; d < 4; ++d) {
        const int64_t nx = cx + kStepX[d], ny = cy + kStepY[d];
        if (!c.Contains(nx, ny)) continue;
        const size_t j = c.Index(nx, ny);
        if (t.label[j] < 0 || t.label[j] == t.label[i]) continue;
        on_gvd = true;
        const double dist_m = std::max(0.5 * (t.distance[i] + t.distance[j]), 1.0) * c.cell_m;
        // Each pair of neighbouring cells is seen from both sides: half the weight each time.
        const double add = 0.5 / (dist_m * dist_m);
        weight(t.label[i], t.label[j]) += add;
        weight(t.label[j], t.label[i]) += add;
      }
      gvd_points += on_gvd;
    }
  }
  return weight;
}

/// Spectral clustering of the building graph into k clusters: k-means on the rows of the
/// normalised Laplacian's k smallest eigenvectors.
absl::StatusOr<std::vector<int>> SpectralClusters(const Eigen::MatrixXd& weight, int k) {
  const Eigen::Index n = weight.rows();
  if (k <= 1) return std::vector<int>(static_cast<size_t>(n), 0);
  const Eigen::VectorXd degree = weight.rowwise().sum();
  Eigen::VectorXd inv_sqrt(n);
  for (Eigen::Index i = 0; i < n; ++i) inv_sqrt(i) = degree(i) > 0 ? 1 / std::sqrt(degree(i)) : 0;
  const Eigen::MatrixXd laplacian =
      Eigen::MatrixXd::Identity(n, n) - inv_sqrt.asDiagonal() * weight * inv_sqrt.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(laplacian);
  if (solver.info() != Eigen::Success) return absl::InternalError("eigensolver failed");
  Eigen::MatrixXd u = solver.eigenvectors().leftCols(k);  // smallest eigenvalues first
  for (Eigen::Index i = 0; i < n; ++i) {
    const double norm = u.row(i).norm();
    if (norm > 0) u.row(i) /= norm;
  }
  return KMeans(u, k);
}

/// Regions numbered by their first building, each centred on its buildings' mean centre.
std::vector<Region> NumberRegions(const std::vector<int>& cluster, int k,
                                  const std::vector<Building>& buildings) {
  std::vector<Region> regions;
  std::vector<int> region_of_cluster(static_cast<size_t>(k), -1);
  for (size_t i = 0; i < buildings.size(); ++i) {
    int& r = region_of_cluster[static_cast<size_t>(cluster[i])];
    if (r < 0) {
      r = static_cast<int>(regions.size());
      regions.push_back({static_cast<uint32_t>(r), {}, {}});
    }
    Region& region = regions[static_cast<size_t>(r)];
    const Rect2& f = buildings[i].footprint;
    const double m = static_cast<double>(region.buildings.size());
    region.center = {(region.center.x * m + 0.5 * (f.min_x + f.max_x)) / (m + 1),
                     (region.center.y * m + 0.5 * (f.min_y + f.max_y)) / (m + 1)};
    region.buildings.push_back(buildings[i].name);
  }
  return regions;
}

}  // namespace

absl::StatusOr<RegionsResult> ComputeRegions(const OccupancyGrid& grid, const RegionConfig& config,
                                             std::vector<Building> buildings) {
  RegionsResult result;
  if (buildings.size() > config.max_buildings) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "buildings: ", buildings.size(), " exceed the limit of ", config.max_buildings));
  }
  result.buildings = buildings;
  if (buildings.empty()) return result;
  ASSIGN_OR_RETURN(const CoarseGrid coarse, PlanCoarseGrid(grid, config, buildings));
  const Territories territories = GrowTerritories(coarse, BlockedCells(grid, coarse), buildings);
  const auto n = static_cast<Eigen::Index>(buildings.size());
  const Eigen::MatrixXd weight = BorderWeights(coarse, territories, n, result.gvd_points);
  const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(n)))));
  ASSIGN_OR_RETURN(const std::vector<int> cluster, SpectralClusters(weight, k));
  result.regions = NumberRegions(cluster, k, buildings);
  return result;
}

}  // namespace ella::engine
