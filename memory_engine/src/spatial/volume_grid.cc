#include "spatial/volume_grid.h"

#include <algorithm>

namespace ella::engine {

using perception::kBlockSide;

void VolumeGrid::Mark(const perception::BlockIndex& block,
                      const std::vector<perception::VoxelSample>& voxels,
                      std::vector<ColumnIndex>* columns) {
  const auto [number, inserted] = block_numbers_.Insert(BlockKey(block.x, block.y, block.z));
  if (inserted) {
    occupancy_.emplace_back();
    const auto [column, new_column] = column_numbers_.Insert(PackXy(block.x, block.y));
    if (new_column) column_zs_.emplace_back();
    std::vector<int32_t>& zs = column_zs_[column];
    zs.insert(std::upper_bound(zs.begin(), zs.end(), block.z), block.z);
  }
  Occupancy& bits = occupancy_[number];
  uint64_t listed = 0;  // bit ly * 8 + lx: the block's columns already appended
  for (const perception::VoxelSample& s : voxels) {
    if (!bits.test(s.index)) {
      bits.set(s.index);
      ++voxel_count_;
    }
    const uint64_t column = uint64_t{1} << (s.index % (kBlockSide * kBlockSide));
    if (columns != nullptr && (listed & column) == 0) {
      listed |= column;
      const perception::VoxelCoord v = perception::VoxelAt(block, s.index);
      columns->push_back({v.x, v.y});
    }
  }
}

void VolumeGrid::ColumnVoxels(int32_t x, int32_t y, std::vector<int32_t>& out) const {
  const int32_t bx = perception::FloorDiv(x, kBlockSide), by = perception::FloorDiv(y, kBlockSide);
  const std::optional<uint32_t> column = column_numbers_.Find(PackXy(bx, by));
  if (!column) return;
  const int32_t lx = x - bx * kBlockSide, ly = y - by * kBlockSide;
  for (int32_t bz : column_zs_[*column]) {
    const Occupancy& bits = occupancy_[*block_numbers_.Find(BlockKey(bx, by, bz))];
    for (int32_t lz = 0; lz < kBlockSide; ++lz) {
      if (bits.test(static_cast<size_t>((lz * kBlockSide + ly) * kBlockSide + lx))) {
        out.push_back(bz * kBlockSide + lz);
      }
    }
  }
}

}  // namespace ella::engine
