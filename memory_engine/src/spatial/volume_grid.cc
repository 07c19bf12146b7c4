#include "spatial/volume_grid.h"

#include <algorithm>

namespace ella::engine {

using perception::kBlockSide;

void VolumeGrid::Mark(const perception::BlockIndex& block,
                      const std::vector<perception::VoxelSample>& voxels,
                      std::vector<ColumnIndex>* columns) {
  auto [it, inserted] = blocks_.try_emplace(block);
  if (inserted) {
    std::vector<int32_t>& zs = block_columns_[PackXy(block.x, block.y)];
    zs.insert(std::upper_bound(zs.begin(), zs.end(), block.z), block.z);
  }
  uint64_t listed = 0;  // bit ly * 8 + lx: the block's columns already appended
  for (const perception::VoxelSample& s : voxels) {
    if (!it->second.test(s.index)) {
      it->second.set(s.index);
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
  auto column = block_columns_.find(PackXy(bx, by));
  if (column == block_columns_.end()) return;
  const int32_t lx = x - bx * kBlockSide, ly = y - by * kBlockSide;
  for (int32_t bz : column->second) {
    const auto& bits = blocks_.at({bx, by, bz});
    for (int32_t lz = 0; lz < kBlockSide; ++lz) {
      if (bits.test(static_cast<size_t>((lz * kBlockSide + ly) * kBlockSide + lx))) {
        out.push_back(bz * kBlockSide + lz);
      }
    }
  }
}

}  // namespace ella::engine
