#pragma once

// Building spatial memory for tests: synthetic frames through perception into the engine, and
// hand-made voxel columns for exact occupancy layouts.
#include <map>
#include <string>
#include <vector>

#include "ella/engine/engine.h"
#include "ella/perception/object_candidates.h"
#include "ella/perception/volume_integrator.h"
#include "synthetic_world.h"

namespace ella::testing {

/// Integrates frames of `world` seen from each eye towards each target (pairwise).
void ObserveWorld(engine::Engine& engine, const std::string& agent, const SyntheticWorld& world,
                  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& views,
                  uint32_t side = 160, double voxel_size_m = 0.1);

/// Renders the world from eye towards target and turns the masks of the given labels into
/// object observations (perception's candidates in the engine's form).
std::vector<engine::ObjectObservation> ObserveObjects(const SyntheticWorld& world,
                                                      const Eigen::Vector3d& eye,
                                                      const Eigen::Vector3d& target,
                                                      const std::map<uint32_t, std::string>& tags);

/// A voxel delta (0.1 m voxels) holding, for each cell of [x0, x1) x [y0, y1) in metres, a
/// column of voxels from z = 0 up to `height_m` (ground: a single voxel below z = 0).
perception::VoxelDelta ColumnsDelta(double x0, double y0, double x1, double y1, double height_m);

}  // namespace ella::testing
