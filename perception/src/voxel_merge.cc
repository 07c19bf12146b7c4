#include "ella/perception/voxel_merge.h"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <utility>

namespace ella::perception {

size_t MergeVoxelSamples(std::vector<VoxelSample>& stored, const std::vector<VoxelSample>& delta) {
  std::vector<VoxelSample> merged;
  merged.reserve(stored.size() + delta.size());
  size_t added = 0;
  auto s = stored.begin();
  for (const VoxelSample& d : delta) {
    while (s != stored.end() && s->index < d.index) merged.push_back(*s++);
    if (s != stored.end() && s->index == d.index) {
      VoxelSample m = *s++;
      const uint64_t total = static_cast<uint64_t>(m.hits) + d.hits;
      const auto mix = [&](uint8_t a, uint8_t b) {
        return static_cast<uint8_t>(
            (static_cast<uint64_t>(a) * m.hits + static_cast<uint64_t>(b) * d.hits + total / 2) /
            total);
      };
      m.r = mix(m.r, d.r), m.g = mix(m.g, d.g), m.b = mix(m.b, d.b);
      m.hits = static_cast<uint32_t>(std::min<uint64_t>(total, 65535));
      merged.push_back(m);
    } else {
      merged.push_back(d);
      ++added;
    }
  }
  merged.insert(merged.end(), s, stored.end());
  stored = std::move(merged);
  return added;
}

void MergeVoxelDelta(VoxelDelta& total, const VoxelDelta& frame) {
  if (total.blocks.empty()) {
    total = frame;
    return;
  }
  std::vector<BlockDelta> merged;
  merged.reserve(total.blocks.size() + frame.blocks.size());
  auto t = total.blocks.begin();
  for (const BlockDelta& f : frame.blocks) {
    while (t != total.blocks.end() && t->block < f.block) merged.push_back(std::move(*t++));
    if (t != total.blocks.end() && t->block == f.block) {
      MergeVoxelSamples(t->voxels, f.voxels);
      merged.push_back(std::move(*t++));
    } else {
      merged.push_back(f);
    }
  }
  std::move(t, total.blocks.end(), std::back_inserter(merged));
  total.blocks = std::move(merged);
}

}  // namespace ella::perception
