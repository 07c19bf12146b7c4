#include "spatial/region_layer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "absl/strings/str_cat.h"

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
  Rect2 box = buildings.front().footprint;
  for (const Building& b : buildings) {
    box = {std::min(box.min_x, b.footprint.min_x), std::min(box.min_y, b.footprint.min_y),
           std::max(box.max_x, b.footprint.max_x), std::max(box.max_y, b.footprint.max_y)};
  }
  const double g = config.grid_cell_m;
  const double x0 = box.min_x - config.margin_m, y0 = box.min_y - config.margin_m;
  const auto w = static_cast<int64_t>(std::ceil((box.max_x + config.margin_m - x0) / g));
  const auto h = static_cast<int64_t>(std::ceil((box.max_y + config.margin_m - y0) / g));
  const auto fine = static_cast<int64_t>(std::ceil(g / grid.cell_size_m()));
  if (static_cast<uint64_t>(w * fine) * static_cast<uint64_t>(h * fine) > config.max_grid_cells) {
    return absl::ResourceExhaustedError(absl::StrCat("the buildings span ", w * g, " m x ", h * g,
                                                     " m, more than the region grid allows"));
  }

  // A coarse cell is blocked when any of its occupancy cells is an obstacle, so that walls one
  // cell thick still separate; footprints seed one coarse cell wider to clear their own walls.
  const CellIndex fine_min = grid.CellOf(x0, y0);
  std::vector<CellState> states;
  grid.CopyWindow(fine_min, static_cast<uint32_t>(w * fine), static_cast<uint32_t>(h * fine),
                  states, nullptr);
  const size_t cells = static_cast<size_t>(w * h);
  std::vector<uint8_t> blocked(cells, 0);
  for (int64_t cy = 0; cy < h; ++cy) {
    for (int64_t cx = 0; cx < w; ++cx) {
      bool obstacle = false;
      for (int64_t fy = cy * fine; fy < (cy + 1) * fine && !obstacle; ++fy) {
        for (int64_t fx = cx * fine; fx < (cx + 1) * fine && !obstacle; ++fx) {
          obstacle = states[static_cast<size_t>(fy * w * fine + fx)] == CellState::kObstacle;
        }
      }
      blocked[static_cast<size_t>(cy * w + cx)] = obstacle;
    }
  }

  // Multi-source BFS from the footprints (4-connected).
  std::vector<int32_t> label(cells, -1), distance(cells, -1);
  std::deque<size_t> queue;
  for (size_t b = 0; b < buildings.size(); ++b) {
    const Rect2& f = buildings[b].footprint;
    const auto cx0 = std::clamp<int64_t>(static_cast<int64_t>((f.min_x - x0) / g) - 1, 0, w - 1);
    const auto cx1 = std::clamp<int64_t>(static_cast<int64_t>((f.max_x - x0) / g) + 1, 0, w - 1);
    const auto cy0 = std::clamp<int64_t>(static_cast<int64_t>((f.min_y - y0) / g) - 1, 0, h - 1);
    const auto cy1 = std::clamp<int64_t>(static_cast<int64_t>((f.max_y - y0) / g) + 1, 0, h - 1);
    for (int64_t cy = cy0; cy <= cy1; ++cy) {
      for (int64_t cx = cx0; cx <= cx1; ++cx) {
        const auto i = static_cast<size_t>(cy * w + cx);
        if (label[i] >= 0) continue;
        label[i] = static_cast<int32_t>(b);
        distance[i] = 0;
        queue.push_back(i);
      }
    }
  }
  constexpr int64_t kStepX[4] = {1, -1, 0, 0}, kStepY[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const size_t i = queue.front();
    queue.pop_front();
    const int64_t cx = static_cast<int64_t>(i) % w, cy = static_cast<int64_t>(i) / w;
    for (int d = 0; d < 4; ++d) {
      const int64_t nx = cx + kStepX[d], ny = cy + kStepY[d];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const auto j = static_cast<size_t>(ny * w + nx);
      if (label[j] >= 0 || blocked[j]) continue;
      label[j] = label[i];
      distance[j] = distance[i] + 1;
      queue.push_back(j);
    }
  }

  // GVD points and the weighted building graph.
  const auto n = static_cast<Eigen::Index>(buildings.size());
  Eigen::MatrixXd weight = Eigen::MatrixXd::Zero(n, n);
  for (int64_t cy = 0; cy < h; ++cy) {
    for (int64_t cx = 0; cx < w; ++cx) {
      const auto i = static_cast<size_t>(cy * w + cx);
      if (label[i] < 0 || distance[i] == 0) continue;
      bool on_gvd = false;
      for (int d = 0; d < 4; ++d) {
        const int64_t nx = cx + kStepX[d], ny = cy + kStepY[d];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const auto j = static_cast<size_t>(ny * w + nx);
        if (label[j] < 0 || label[j] == label[i]) continue;
        on_gvd = true;
        const double dist_m = std::max(0.5 * (distance[i] + distance[j]), 1.0) * g;
        // Each pair of neighbouring cells is seen from both sides: half the weight each time.
        const double add = 0.5 / (dist_m * dist_m);
        weight(label[i], label[j]) += add;
        weight(label[j], label[i]) += add;
      }
      result.gvd_points += on_gvd;
    }
  }

  const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(n)))));
  std::vector<int> cluster(static_cast<size_t>(n), 0);
  if (k > 1) {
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
    cluster = KMeans(u, k);
  }
  // Regions numbered by their first building.
  std::vector<int> region_of_cluster(static_cast<size_t>(k), -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    int& r = region_of_cluster[static_cast<size_t>(cluster[static_cast<size_t>(i)])];
    if (r < 0) {
      r = static_cast<int>(result.regions.size());
      result.regions.push_back({static_cast<uint32_t>(r), {}, {}});
    }
    Region& region = result.regions[static_cast<size_t>(r)];
    const Rect2& f = buildings[static_cast<size_t>(i)].footprint;
    const double m = static_cast<double>(region.buildings.size());
    region.center = {(region.center.x * m + 0.5 * (f.min_x + f.max_x)) / (m + 1),
                     (region.center.y * m + 0.5 * (f.min_y + f.max_y)) / (m + 1)};
    region.buildings.push_back(buildings[static_cast<size_t>(i)].name);
  }
  return result;
}

}  // namespace ella::engine
