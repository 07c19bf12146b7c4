#include "walk_grid.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace ella::sim {

WalkGrid::WalkGrid(const Town& town, const Config& config) : config_(config) {
  side_ = static_cast<int>(std::ceil(town.size_m / config_.cell_m));
  free_.assign(static_cast<size_t>(side_) * side_, 1);
  const double r = config_.body_radius_m;
  for (int y = 0; y < side_; ++y)
    for (int x = 0; x < side_; ++x) {
      const Vec2 c{(x + 0.5) * config_.cell_m, (y + 0.5) * config_.cell_m};
      if (c.x < r || c.y < r || c.x > town.size_m - r || c.y > town.size_m - r)
        free_[static_cast<size_t>(y) * side_ + x] = 0;
    }
  for (const Building& b : town.buildings) {
    const Rect box = b.footprint.Inflated(r);
    const int x0 = std::max(0, static_cast<int>(box.min.x / config_.cell_m));
    const int y0 = std::max(0, static_cast<int>(box.min.y / config_.cell_m));
    const int x1 = std::min(side_ - 1, static_cast<int>(box.max.x / config_.cell_m));
    const int y1 = std::min(side_ - 1, static_cast<int>(box.max.y / config_.cell_m));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 c{(x + 0.5) * config_.cell_m, (y + 0.5) * config_.cell_m};
        if (b.footprint.DistanceTo(c) < r) free_[static_cast<size_t>(y) * side_ + x] = 0;
      }
  }
}

int WalkGrid::Index(Vec2 p) const {
  const int x = static_cast<int>(std::floor(p.x / config_.cell_m));
  const int y = static_cast<int>(std::floor(p.y / config_.cell_m));
  if (x < 0 || y < 0 || x >= side_ || y >= side_) return -1;
  return y * side_ + x;
}

Vec2 WalkGrid::Centre(int index) const {
  return {(index % side_ + 0.5) * config_.cell_m, (index / side_ + 0.5) * config_.cell_m};
}

bool WalkGrid::Free(Vec2 p) const {
  const int i = Index(p);
  return i >= 0 && free_[i];
}

std::vector<uint8_t> WalkGrid::ReachableFrom(Vec2 from) const {
  std::vector<uint8_t> seen(free_.size(), 0);
  const int start = Index(from);
  if (start < 0 || !free_[start]) return seen;
  std::queue<int> frontier;
  frontier.push(start);
  seen[start] = 1;
  while (!frontier.empty()) {
    const int i = frontier.front();
    frontier.pop();
    const int x = i % side_, y = i / side_;
    const int next[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= side_ || n[1] >= side_) continue;
      const int j = n[1] * side_ + n[0];
      if (free_[j] && !seen[j]) {
        seen[j] = 1;
        frontier.push(j);
      }
    }
  }
  return seen;
}

bool WalkGrid::Reachable(const std::vector<uint8_t>& mask, Vec2 p) const {
  const int i = Index(p);
  return i >= 0 && mask[i];
}

std::vector<Vec2> WalkGrid::Path(Vec2 from, Vec2 to) const {
  int start = Index(from);
  const int goal = Index(to);
  if (start < 0 || goal < 0 || !free_[goal]) return {};
  // A free body may stand in a cell whose centre is too close to a wall: start next to it.
  for (int k = 0; k < 9 && !free_[start]; ++k) {
    const int x = start % side_ + k % 3 - 1, y = start / side_ + k / 3 - 1;
    if (x >= 0 && y >= 0 && x < side_ && y < side_ && free_[y * side_ + x]) start = y * side_ + x;
  }
  if (!free_[start]) return {};
  // A* with the octile heuristic; diagonal moves only where both side cells are free, so the
  // body never clips a building corner.
  std::vector<float> cost(free_.size(), INFINITY);
  std::vector<int> parent(free_.size(), -1);
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  auto heuristic = [&](int i) {
    const float dx = std::abs(i % side_ - goal % side_), dy = std::abs(i / side_ - goal / side_);
    return std::max(dx, dy) + 0.41421356f * std::min(dx, dy);
  };
  cost[start] = 0;
  open.push({heuristic(start), start});
  while (!open.empty()) {
    const auto [f, i] = open.top();
    open.pop();
    if (i == goal) break;
    if (f - heuristic(i) > cost[i] + 1e-3f) continue;
    const int x = i % side_, y = i / side_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= side_ || ny >= side_) continue;
        const int j = ny * side_ + nx;
        if (!free_[j]) continue;
        if (dx && dy && (!free_[y * side_ + nx] || !free_[ny * side_ + x])) continue;
        const float step = (dx && dy) ? 1.41421356f : 1.0f;
        if (cost[i] + step < cost[j]) {
          cost[j] = cost[i] + step;
          parent[j] = i;
          open.push({cost[j] + heuristic(j), j});
        }
      }
  }
  if (start != goal && parent[goal] < 0) return {};
  std::vector<int> cells;
  for (int i = goal; i != -1; i = parent[i]) cells.push_back(i);
  std::reverse(cells.begin(), cells.end());
  // Keep the cells where the direction changes, plus the exact endpoints.
  std::vector<Vec2> corners{from};
  for (size_t k = 1; k + 1 < cells.size(); ++k) {
    const int d0 = cells[k] - cells[k - 1], d1 = cells[k + 1] - cells[k];
    if (d0 != d1) corners.push_back(Centre(cells[k]));
  }
  corners.push_back(to);
  return corners;
}

}  // namespace ella::sim
