#pragma once

// Adding voxel evidence together, the same way on both sides: the agent sums the deltas of
// consecutive frames before sending them, and the memory engine adds a delta to what a block
// already holds.
#include <cstddef>
#include <vector>

#include "ella/perception/voxel_layout.h"

namespace ella::perception {

/// Adds `delta`'s samples to `stored` (both by ascending index): hits add (saturating at 65535,
/// what a stored block keeps), colours become the hit-weighted mean. Returns how many voxels were
/// new to `stored`.
size_t MergeVoxelSamples(std::vector<VoxelSample>& stored, const std::vector<VoxelSample>& delta);

/// Adds a frame's delta (blocks by ascending index) to `total`, one of the same voxel size whose
/// blocks are also by ascending index: a block in both gets its samples merged, the others are
/// taken over. `total` keeps its order.
void MergeVoxelDelta(VoxelDelta& total, const VoxelDelta& frame);

}  // namespace ella::perception
