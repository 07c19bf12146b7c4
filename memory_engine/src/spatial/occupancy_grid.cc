#include "spatial/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace ella::engine {
namespace {

constexpr float kUnknownHeight = std::numeric_limits<float>::quiet_NaN();

}  // namespace

CellIndex OccupancyGrid::CellOf(double x, double y) const {
  return {static_cast<int32_t>(std::floor(x / config_.cell_size_m)),
          static_cast<int32_t>(std::floor(y / config_.cell_size_m))};
}

uint64_t OccupancyGrid::BlockKey(CellIndex c, size_t& offset) const {
  const int32_t n = config_.cells_per_block;
  const int32_t bx = perception::FloorDiv(c.x, n), by = perception::FloorDiv(c.y, n);
  offset = static_cast<size_t>((c.y - by * n) * n + (c.x - bx * n));
  return PackXy(bx, by);
}

const OccupancyGrid::Block* OccupancyGrid::FindBlock(CellIndex c, size_t& offset) const {
  auto it = blocks_.find(BlockKey(c, offset));
  return it == blocks_.end() ? nullptr : &it->second;
}

CellState OccupancyGrid::State(CellIndex c) const {
  size_t offset = 0;
  const Block* b = FindBlock(c, offset);
  return b == nullptr ? CellState::kUnknown : b->state[offset];
}

float OccupancyGrid::Height(CellIndex c) const {
  size_t offset = 0;
  const Block* b = FindBlock(c, offset);
  return b == nullptr ? kUnknownHeight : b->height[offset];
}

float OccupancyGrid::StandingHeight(const VolumeGrid& volume, CellIndex c,
                                    std::vector<int32_t>& zs) const {
  // The voxel columns whose centres fall in the cell (one when voxels are as large as cells).
  const double voxel = volume.voxel_size_m(), cell = config_.cell_size_m;
  const auto first = static_cast<int32_t>(std::floor(c.x * cell / voxel)) - 1;
  const auto last = static_cast<int32_t>(std::floor((c.x + 1) * cell / voxel)) + 1;
  const auto first_y = static_cast<int32_t>(std::floor(c.y * cell / voxel)) - 1;
  const auto last_y = static_cast<int32_t>(std::floor((c.y + 1) * cell / voxel)) + 1;
  zs.clear();
  for (int32_t vx = first; vx <= last; ++vx) {
    if (static_cast<int32_t>(std::floor((vx + 0.5) * voxel / cell)) != c.x) continue;
    for (int32_t vy = first_y; vy <= last_y; ++vy) {
      if (static_cast<int32_t>(std::floor((vy + 0.5) * voxel / cell)) != c.y) continue;
      volume.ColumnVoxels(vx, vy, zs);
    }
  }
  if (zs.empty()) return kUnknownHeight;
  std::sort(zs.begin(), zs.end());
  zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
  // The lowest surface with a person's height of free space above it; a column with none
  // (a wall seen higher than a person) stands at its top.
  for (size_t i = 0; i < zs.size(); ++i) {
    const double top = (zs[i] + 1) * voxel;
    if (i + 1 == zs.size() || zs[i + 1] * voxel - top >= config_.person_height_m) {
      return static_cast<float>(top);
    }
  }
  return static_cast<float>((zs.back() + 1) * voxel);
}

uint64_t OccupancyGrid::Update(const VolumeGrid& volume, const std::vector<ColumnIndex>& columns) {
  const double ratio = volume.voxel_size_m() / config_.cell_size_m;
  std::vector<uint64_t> cells;
  cells.reserve(columns.size());
  for (const ColumnIndex& col : columns) {
    cells.push_back(PackXy(static_cast<int32_t>(std::floor((col.x + 0.5) * ratio)),
                           static_cast<int32_t>(std::floor((col.y + 0.5) * ratio))));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());

  // Standing heights of the touched cells; which cells of which blocks changed.
  const int32_t n = config_.cells_per_block;
  std::unordered_map<uint64_t, std::vector<bool>> height_changed;  ///< by block key
  std::vector<int32_t> scratch;
  uint64_t changed = 0;
  for (uint64_t key : cells) {
    const CellIndex c{static_cast<int32_t>(static_cast<uint32_t>(key >> 32)),
                      static_cast<int32_t>(static_cast<uint32_t>(key))};
    size_t offset = 0;
    const uint64_t block_key = BlockKey(c, offset);
    auto [it, inserted] = blocks_.try_emplace(block_key);
    if (inserted) {
      it->second.height.assign(static_cast<size_t>(n * n), kUnknownHeight);
      it->second.state.assign(static_cast<size_t>(n * n), CellState::kUnknown);
    }
    float& height = it->second.height[offset];
    const float updated = StandingHeight(volume, c, scratch);
    if (updated == height || (std::isnan(updated) && std::isnan(height))) continue;
    height = updated;
    ++changed;
    std::vector<bool>& flags = height_changed[block_key];
    flags.resize(static_cast<size_t>(n * n));
    flags[offset] = true;
  }

  // States of every cell in a block with a changed height or next to one, a block at a time.
  std::vector<uint64_t> restate;
  for (const auto& [block_key, flags] : height_changed) {
    const auto bx = static_cast<int32_t>(static_cast<uint32_t>(block_key >> 32));
    const auto by = static_cast<int32_t>(static_cast<uint32_t>(block_key));
    for (int32_t dy = -1; dy <= 1; ++dy) {
      for (int32_t dx = -1; dx <= 1; ++dx) restate.push_back(PackXy(bx + dx, by + dy));
    }
  }
  std::sort(restate.begin(), restate.end());
  restate.erase(std::unique(restate.begin(), restate.end()), restate.end());
  for (uint64_t block_key : restate) {
    auto it = blocks_.find(block_key);
    if (it == blocks_.end()) continue;  // unknown cells stay unknown
    auto flags = height_changed.find(block_key);
    changed += RestateBlock(block_key, it->second,
                            flags == height_changed.end() ? nullptr : &flags->second);
  }
  return changed;
}

uint64_t OccupancyGrid::RestateBlock(uint64_t block_key, Block& block,
                                     const std::vector<bool>* height_changed) const {
  // The block's heights with a one-cell border from its neighbours.
  const int32_t n = config_.cells_per_block, side = n + 2;
  const auto bx = static_cast<int32_t>(static_cast<uint32_t>(block_key >> 32));
  const auto by = static_cast<int32_t>(static_cast<uint32_t>(block_key));
  std::vector<float> patch(static_cast<size_t>(side * side), kUnknownHeight);
  for (int32_t dy = -1; dy <= 1; ++dy) {
    for (int32_t dx = -1; dx <= 1; ++dx) {
      auto it = blocks_.find(PackXy(bx + dx, by + dy));
      if (it == blocks_.end()) continue;
      for (int32_t ly = 0; ly < n; ++ly) {
        const int32_t py = dy * n + ly + 1;
        if (py < 0 || py >= side) continue;
        for (int32_t lx = 0; lx < n; ++lx) {
          const int32_t px = dx * n + lx + 1;
          if (px < 0 || px >= side) continue;
          patch[static_cast<size_t>(py * side + px)] =
              it->second.height[static_cast<size_t>(ly * n + lx)];
        }
      }
    }
  }
  uint64_t changed = 0;
  for (int32_t ly = 0; ly < n; ++ly) {
    for (int32_t lx = 0; lx < n; ++lx) {
      const float h = patch[static_cast<size_t>((ly + 1) * side + lx + 1)];
      CellState state = std::isnan(h) ? CellState::kUnknown : CellState::kFree;
      for (int32_t dy = -1; dy <= 1 && state == CellState::kFree; ++dy) {
        for (int32_t dx = -1; dx <= 1; ++dx) {
          const float nh = patch[static_cast<size_t>((ly + 1 + dy) * side + lx + 1 + dx)];
          if (!std::isnan(nh) && std::abs(nh - h) > config_.max_step_m) {
            state = CellState::kObstacle;
            break;
          }
        }
      }
      const auto i = static_cast<size_t>(ly * n + lx);
      if (block.state[i] == state) continue;
      block.state[i] = state;
      if (height_changed == nullptr || !(*height_changed)[i]) ++changed;
    }
  }
  return changed;
}

OccupancyStats OccupancyGrid::Stats() const {
  OccupancyStats stats;
  for (const auto& [key, block] : blocks_) {
    for (CellState s : block.state) {
      if (s == CellState::kUnknown) continue;
      ++stats.known_cells;
      (s == CellState::kFree ? stats.free_cells : stats.obstacle_cells)++;
    }
  }
  if (auto bounds = KnownBounds()) {
    const double cell = config_.cell_size_m;
    stats.bounds = Rect2{bounds->first.x * cell, bounds->first.y * cell,
                         (bounds->second.x + 1) * cell, (bounds->second.y + 1) * cell};
  }
  return stats;
}

std::optional<std::pair<CellIndex, CellIndex>> OccupancyGrid::KnownBounds() const {
  std::optional<std::pair<CellIndex, CellIndex>> bounds;
  const int32_t n = config_.cells_per_block;
  for (const auto& [key, block] : blocks_) {
    const int32_t bx = static_cast<int32_t>(static_cast<uint32_t>(key >> 32));
    const int32_t by = static_cast<int32_t>(static_cast<uint32_t>(key));
    for (int32_t i = 0; i < n * n; ++i) {
      if (block.state[static_cast<size_t>(i)] == CellState::kUnknown) continue;
      const CellIndex c{bx * n + i % n, by * n + i / n};
      if (!bounds) {
        bounds = {c, c};
        continue;
      }
      bounds->first = {std::min(bounds->first.x, c.x), std::min(bounds->first.y, c.y)};
      bounds->second = {std::max(bounds->second.x, c.x), std::max(bounds->second.y, c.y)};
    }
  }
  return bounds;
}

void OccupancyGrid::ForEachKnownCell(
    CellIndex min, CellIndex max,
    const std::function<void(CellIndex, CellState, float)>& visit) const {
  const int32_t n = config_.cells_per_block;
  const int64_t bx0 = perception::FloorDiv(min.x, n), bx1 = perception::FloorDiv(max.x, n);
  const int64_t by0 = perception::FloorDiv(min.y, n), by1 = perception::FloorDiv(max.y, n);
  const auto visit_block = [&](int32_t bx, int32_t by, const Block& block) {
    for (int32_t ly = 0; ly < n; ++ly) {
      const int32_t y = by * n + ly;
      if (y < min.y || y > max.y) continue;
      for (int32_t lx = 0; lx < n; ++lx) {
        const int32_t x = bx * n + lx;
        if (x < min.x || x > max.x) continue;
        const auto i = static_cast<size_t>(ly * n + lx);
        if (block.state[i] != CellState::kUnknown) visit({x, y}, block.state[i], block.height[i]);
      }
    }
  };
  // Whichever is fewer: the window's blocks (one lookup each) or the stored blocks.
  if ((bx1 - bx0 + 1) * (by1 - by0 + 1) <= static_cast<int64_t>(blocks_.size())) {
    for (int64_t by = by0; by <= by1; ++by) {
      for (int64_t bx = bx0; bx <= bx1; ++bx) {
        auto it = blocks_.find(PackXy(static_cast<int32_t>(bx), static_cast<int32_t>(by)));
        if (it != blocks_.end()) {
          visit_block(static_cast<int32_t>(bx), static_cast<int32_t>(by), it->second);
        }
      }
    }
    return;
  }
  for (const auto& [key, block] : blocks_) {
    const auto bx = static_cast<int32_t>(static_cast<uint32_t>(key >> 32));
    const auto by = static_cast<int32_t>(static_cast<uint32_t>(key));
    if (bx >= bx0 && bx <= bx1 && by >= by0 && by <= by1) visit_block(bx, by, block);
  }
}

void OccupancyGrid::CopyWindow(CellIndex min, uint32_t width, uint32_t height,
                               std::vector<CellState>& states, std::vector<float>* heights) const {
  const size_t cells = static_cast<size_t>(width) * height;
  states.assign(cells, CellState::kUnknown);
  if (heights != nullptr) heights->assign(cells, kUnknownHeight);
  const CellIndex max{min.x + static_cast<int32_t>(width) - 1,
                      min.y + static_cast<int32_t>(height) - 1};
  ForEachKnownCell(min, max, [&](CellIndex c, CellState state, float standing) {
    const size_t out = static_cast<size_t>(c.y - min.y) * width + static_cast<size_t>(c.x - min.x);
    states[out] = state;
    if (heights != nullptr) (*heights)[out] = standing;
  });
}

}  // namespace ella::engine
