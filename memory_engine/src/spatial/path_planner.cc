#include "spatial/path_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "absl/strings/str_cat.h"

namespace ella::engine {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr uint8_t kNoParent = 255;
constexpr int32_t kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int32_t kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
/// Chamfer distance units per cell step: 5 straight, 7 diagonal (within 1% of Euclidean).
constexpr uint16_t kStraight = 5, kDiagonal = 7;

/// Cells [min, max] inclusive, in cell indices.
struct CellBox {
  CellIndex min, max;
  uint64_t cells() const {
    return static_cast<uint64_t>(max.x - min.x + 1) * static_cast<uint64_t>(max.y - min.y + 1);
  }
  void Include(CellIndex c) {
    min = {std::min(min.x, c.x), std::min(min.y, c.y)};
    max = {std::max(max.x, c.x), std::max(max.y, c.y)};
  }
  CellBox Grown(int32_t by) const { return {{min.x - by, min.y - by}, {max.x + by, max.y + by}}; }
};

/// Where a path may end: any point within `tolerance_m` of the goal rectangle (Euclidean
/// distance to the rectangle, 0 inside it). `cells` bounds those points, for the heuristic and
/// the search window.
struct GoalRegion {
  Rect2 rect;
  double tolerance_m = 0;
  CellBox cells;

  bool Contains(double x, double y) const {
    const double dx = std::max({rect.min_x - x, 0.0, x - rect.max_x});
    const double dy = std::max({rect.min_y - y, 0.0, y - rect.max_y});
    return std::hypot(dx, dy) <= tolerance_m;
  }
};

/// The window's states, obstacle distances and the A* search over them.
class WindowSearch {
 public:
  WindowSearch(const OccupancyGrid& grid, const PlannerConfig& config, const CellBox& box)
      : grid_(grid), config_(config), box_(box) {
    width_ = static_cast<uint32_t>(box.max.x - box.min.x + 1);
    height_ = static_cast<uint32_t>(box.max.y - box.min.y + 1);
    grid.CopyWindow(box.min, width_, height_, states_, &heights_);
    ComputeObstacleDistance();
  }

  bool Contains(CellIndex c) const {
    return c.x >= box_.min.x && c.x <= box_.max.x && c.y >= box_.min.y && c.y <= box_.max.y;
  }
  size_t IndexOf(CellIndex c) const {
    return static_cast<size_t>(c.y - box_.min.y) * width_ + static_cast<size_t>(c.x - box_.min.x);
  }
  CellIndex CellAt(size_t i) const {
    return {box_.min.x + static_cast<int32_t>(i % width_),
            box_.min.y + static_cast<int32_t>(i / width_)};
  }
  bool Blocked(size_t i) const { return states_[i] == CellState::kObstacle; }

  /// Weight of entering cell i (the paper's cell weights plus the obstacle penalty).
  double Weight(size_t i) const {
    const double base = states_[i] == CellState::kFree ? config_.free_cost : config_.unknown_cost;
    const double d_cells = std::max<double>(distance_[i], kStraight) / kStraight;
    return base + config_.obstacle_penalty / d_cells;
  }
  double MinWeight() const {
    return std::min(config_.free_cost, config_.unknown_cost) +
           config_.obstacle_penalty / config_.max_obstacle_distance_cells;
  }

  Vec3 CentreOf(CellIndex c) const {
    const double cell = grid_.cell_size_m();
    const float h = Contains(c) ? heights_[IndexOf(c)] : std::numeric_limits<float>::quiet_NaN();
    return {(c.x + 0.5) * cell, (c.y + 0.5) * cell, std::isnan(h) ? 0.0 : h};
  }

  /// The remainder of `previous` from its point nearest the start, if that is within the
  /// tolerance, ends at the goal and enters no obstacle; its cost is filled in.
  bool ReusePrevious(const PathQuery& query, const GoalRegion& goal, PathResult& out) const;

  /// A* from start to any non-obstacle cell whose centre lies in the goal region, the heuristic
  /// scaled by `weight`.
  PathResult Search(CellIndex start, const GoalRegion& goal, double weight) const;

 private:
  void ComputeObstacleDistance();
  /// Octile distance to the goal's bounding cells: never more than the distance to a goal cell.
  double Heuristic(CellIndex c, const GoalRegion& goal) const {
    const double dx = std::max({goal.cells.min.x - c.x, 0, c.x - goal.cells.max.x});
    const double dy = std::max({goal.cells.min.y - c.y, 0, c.y - goal.cells.max.y});
    return (std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy)) * MinWeight();
  }

  const OccupancyGrid& grid_;
  const PlannerConfig& config_;
  CellBox box_;
  uint32_t width_ = 0, height_ = 0;
  std::vector<CellState> states_;
  std::vector<float> heights_;
  std::vector<uint16_t> distance_;  ///< chamfer units to the nearest obstacle, saturating
};

void WindowSearch::ComputeObstacleDistance() {
  const uint16_t cap = static_cast<uint16_t>(
      std::min<uint32_t>(config_.max_obstacle_distance_cells, 10000) * kStraight);
  distance_.assign(states_.size(), cap);
  for (size_t i = 0; i < states_.size(); ++i) {
    if (states_[i] == CellState::kObstacle) distance_[i] = 0;
  }
  // Two raster passes of the 5-7 chamfer mask, each row in two parts: the terms from the row
  // before (independent across the row, so they vectorise), then the running term along the
  // row. This is the classic recurrence reordered, with the same result; it was four fifths of
  // a plan's time written cell by cell with bounds checks. Values stay below 2^16: cap + 7.
  const size_t w = width_, h = height_;
  const auto relax = [](uint16_t& d, uint32_t via) {
    d = static_cast<uint16_t>(std::min<uint32_t>(d, via));
  };
  const auto from_row = [&](uint16_t* row, const uint16_t* other) {
    relax(row[0], other[0] + kStraight);
    if (w > 1) relax(row[0], other[1] + kDiagonal);
    for (size_t x = 1; x + 1 < w; ++x) {
      const uint32_t via = std::min<uint32_t>(
          other[x] + kStraight, std::min<uint32_t>(other[x - 1], other[x + 1]) + kDiagonal);
      relax(row[x], via);
    }
    if (w > 1) {
      relax(row[w - 1], other[w - 1] + kStraight);
      relax(row[w - 1], other[w - 2] + kDiagonal);
    }
  };
  for (size_t y = 0; y < h; ++y) {
    uint16_t* row = distance_.data() + y * w;
    if (y > 0) from_row(row, row - w);
    for (size_t x = 1; x < w; ++x) relax(row[x], row[x - 1] + kStraight);
  }
  for (size_t y = h; y-- > 0;) {
    uint16_t* row = distance_.data() + y * w;
    if (y + 1 < h) from_row(row, row + w);
    for (size_t x = w - 1; x-- > 0;) relax(row[x], row[x + 1] + kStraight);
  }
}

double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b, double& t) {
  const double vx = b.x - a.x, vy = b.y - a.y;
  const double len2 = vx * vx + vy * vy;
  t = len2 > 0 ? std::clamp(((p.x - a.x) * vx + (p.y - a.y) * vy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + t * vx - p.x, a.y + t * vy - p.y);
}

bool WindowSearch::ReusePrevious(const PathQuery& query, const GoalRegion& goal,
                                 PathResult& out) const {
  const std::vector<Vec2>& path = query.previous_path;
  if (path.size() < 2) return false;
  size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity(), best_t = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    double t = 0.0;
    const double d = SegmentDistance(query.start, path[i], path[i + 1], t);
    if (d < best) best = d, nearest = i, best_t = t;
  }
  if (best > config_.reuse_start_tolerance_m) return false;
  if (!goal.Contains(path.back().x, path.back().y)) return false;

  std::vector<Vec2> rest = {query.start};
  rest.push_back({path[nearest].x + best_t * (path[nearest + 1].x - path[nearest].x),
                  path[nearest].y + best_t * (path[nearest + 1].y - path[nearest].y)});
  rest.insert(rest.end(), path.begin() + static_cast<std::ptrdiff_t>(nearest) + 1, path.end());
  // Walks the polyline in steps of a fifth of a cell, charging each cell entered once.
  const double step = grid_.cell_size_m() / 5;
  size_t last = SIZE_MAX;
  double cost = 0.0, length = 0.0;
  for (size_t i = 0; i + 1 < rest.size(); ++i) {
    const double len = std::hypot(rest[i + 1].x - rest[i].x, rest[i + 1].y - rest[i].y);
    length += len;
    const int64_t steps = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(len / step)));
    for (int64_t s = 0; s <= steps; ++s) {
      const double f = static_cast<double>(s) / static_cast<double>(steps);
      const CellIndex c = grid_.CellOf(rest[i].x + f * (rest[i + 1].x - rest[i].x),
                                       rest[i].y + f * (rest[i + 1].y - rest[i].y));
      if (!Contains(c)) return false;
      const size_t index = IndexOf(c);
      if (index == last) continue;
      if (Blocked(index) && !(i == 0 && s == 0)) return false;  // the start may touch a wall
      if (last != SIZE_MAX) cost += Weight(index);
      last = index;
    }
  }
  out = PathResult{};
  out.found = out.reused_previous = true;
  for (const Vec2& p : rest) {
    const Vec3 c = CentreOf(grid_.CellOf(p.x, p.y));
    out.waypoints.push_back({p.x, p.y, c.z});
  }
  out.cost = cost;
  out.length_m = length;
  return true;
}

PathResult WindowSearch::Search(CellIndex start, const GoalRegion& goal, double weight) const {
  PathResult result;
  const size_t n = states_.size();
  std::vector<float> g(n, std::numeric_limits<float>::infinity());
  std::vector<uint8_t> parent(n, kNoParent);
  std::vector<bool> closed(n, false);
  using Entry = std::pair<float, uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const size_t s = IndexOf(start);
  g[s] = 0.0f;
  open.push({static_cast<float>(weight * Heuristic(start, goal)), static_cast<uint32_t>(s)});
  size_t reached = SIZE_MAX;
  while (!open.empty()) {
    const size_t i = open.top().second;
    open.pop();
    if (closed[i]) continue;
    closed[i] = true;
    ++result.expanded;
    const CellIndex c = CellAt(i);
    if (!Blocked(i) &&
        goal.Contains((c.x + 0.5) * grid_.cell_size_m(), (c.y + 0.5) * grid_.cell_size_m())) {
      reached = i;
      break;
    }
    for (uint8_t dir = 0; dir < 8; ++dir) {
      const CellIndex nc{c.x + kDx[dir], c.y + kDy[dir]};
      if (!Contains(nc)) continue;
      const size_t j = IndexOf(nc);
      if (closed[j] || Blocked(j)) continue;
      if (dir >= 4 &&
          (Blocked(IndexOf({c.x + kDx[dir], c.y})) || Blocked(IndexOf({c.x, c.y + kDy[dir]})))) {
        continue;  // no squeezing diagonally between two obstacle cells
      }
      const float cand = g[i] + static_cast<float>((dir >= 4 ? kSqrt2 : 1.0) * Weight(j));
      if (cand >= g[j]) continue;
      g[j] = cand;
      parent[j] = dir;
      open.push(
          {cand + static_cast<float>(weight * Heuristic(nc, goal)), static_cast<uint32_t>(j)});
    }
  }
  if (reached == SIZE_MAX) return result;
  result.found = true;
  result.cost = g[reached];
  std::vector<CellIndex> cells;
  for (size_t i = reached;;) {
    cells.push_back(CellAt(i));
    if (parent[i] == kNoParent) break;
    const CellIndex c = CellAt(i);
    i = IndexOf({c.x - kDx[parent[i]], c.y - kDy[parent[i]]});
  }
  std::reverse(cells.begin(), cells.end());
  // Keeps the first and last cells and those where the direction changes.
  for (size_t k = 0; k < cells.size(); ++k) {
    const bool turn = k > 0 && k + 1 < cells.size() &&
                      (cells[k].x - cells[k - 1].x != cells[k + 1].x - cells[k].x ||
                       cells[k].y - cells[k - 1].y != cells[k + 1].y - cells[k].y);
    if (k == 0 || k + 1 == cells.size() || turn) result.waypoints.push_back(CentreOf(cells[k]));
  }
  for (size_t k = 1; k < cells.size(); ++k) {
    result.length_m +=
        std::hypot(cells[k].x - cells[k - 1].x, cells[k].y - cells[k - 1].y) * grid_.cell_size_m();
  }
  return result;
}

}  // namespace

absl::StatusOr<PathResult> PlanPath(const OccupancyGrid& grid, const PlannerConfig& config,
                                    const PathQuery& query) {
  const double tol = config.goal_tolerance_m;
  const CellIndex start = grid.CellOf(query.start.x, query.start.y);
  const GoalRegion goal{query.goal, tol,
                        CellBox{grid.CellOf(query.goal.min_x - tol, query.goal.min_y - tol),
                                grid.CellOf(query.goal.max_x + tol, query.goal.max_y + tol)}};
  CellBox box{start, start};
  box.Include(goal.cells.min);
  box.Include(goal.cells.max);
  for (const Vec2& p : query.previous_path) box.Include(grid.CellOf(p.x, p.y));
  box = box.Grown(static_cast<int32_t>(std::ceil(config.margin_m / grid.cell_size_m())));
  const auto too_large = [&](const CellBox& b) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "the search window covers ", b.cells(), " cells, more than the planner's limit of ",
        config.max_window_cells, "; plan to an intermediate goal"));
  };
  if (box.cells() > config.max_window_cells) return too_large(box);

  for (int attempt = 0; attempt < 2; ++attempt) {
    const WindowSearch search(grid, config, box);
    PathResult result;
    if (attempt == 0 && search.ReusePrevious(query, goal, result)) return result;
    result = search.Search(start, goal, query.heuristic_weight > 0 ? query.heuristic_weight : 1.0);
    if (result.found || attempt == 1) return result;
    // Not found near the straight line: a detour may lead through the rest of the known map.
    const auto known = grid.KnownBounds();
    if (!known) return result;
    CellBox wider = box;
    wider.Include(known->first);
    wider.Include(known->second);
    wider = wider.Grown(static_cast<int32_t>(std::ceil(config.margin_m / grid.cell_size_m())));
    if (wider.cells() == box.cells() || wider.cells() > config.max_window_cells) return result;
    box = wider;
  }
  return absl::InternalError("unreachable");
}

}  // namespace ella::engine
