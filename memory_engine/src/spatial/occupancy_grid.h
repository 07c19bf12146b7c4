#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

#include "ella/engine/spatial/spatial_types.h"
#include "spatial/volume_grid.h"

namespace ella::engine {

/// Integer coordinates of an occupancy cell: floor(world / cell size).
struct CellIndex {
  int32_t x = 0, y = 0;
};

/// The occupancy map of one place (paper section 4.1.1): hashed blocks of cells_per_block^2
/// cells, each with the lowest height that can accommodate a person and a state. Derived from
/// the volume grid and updated incrementally as voxels arrive.
class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyConfig& config) : config_(config) {}

  /// Recomputes the standing height of the cells holding these voxel columns, then the state of
  /// those cells and their neighbours. Returns how many cells changed.
  uint64_t Update(const VolumeGrid& volume, const std::vector<ColumnIndex>& columns);

  CellState State(CellIndex c) const;
  float Height(CellIndex c) const;  ///< NaN when unknown
  CellIndex CellOf(double x, double y) const;
  double cell_size_m() const { return config_.cell_size_m; }

  OccupancyStats Stats() const;
  /// Known cells' bounding box in cell indices (inclusive), if any.
  std::optional<std::pair<CellIndex, CellIndex>> KnownBounds() const;

  /// Calls visit(cell, state, height) for every known cell in [min, max] (inclusive); the cost
  /// is bounded by the smaller of the window's block count and the map's.
  void ForEachKnownCell(CellIndex min, CellIndex max,
                        const std::function<void(CellIndex, CellState, float)>& visit) const;

  /// Copies states (and heights when asked) of cells [min, min + size) into row-major arrays.
  void CopyWindow(CellIndex min, uint32_t width, uint32_t height, std::vector<CellState>& states,
                  std::vector<float>* heights) const;

 private:
  struct Block {
    std::vector<float> height;  ///< NaN: unknown
    std::vector<CellState> state;
  };
  /// The key of the block holding cell c, and the cell's offset in it.
  uint64_t BlockKey(CellIndex c, size_t& offset) const;
  const Block* FindBlock(CellIndex c, size_t& offset) const;
  float StandingHeight(const VolumeGrid& volume, CellIndex c, std::vector<int32_t>& scratch) const;
  /// Recomputes the states of a block's cells from its heights and its neighbours'; returns how
  /// many changed, not counting cells whose height changed (already counted).
  uint64_t RestateBlock(uint64_t block_key, Block& block,
                        const std::vector<bool>* height_changed) const;

  OccupancyConfig config_;
  std::unordered_map<uint64_t, Block> blocks_;  ///< PackXy(block x, block y)
};

}  // namespace ella::engine
