#pragma once

// Requests of the SpatialMemory service built from perception's results, for agents that do
// perception on their side (paper section 4.1.1).
#include <string>
#include <vector>

#include "ella/memory/v1/spatial_memory.pb.h"
#include "ella/perception/object_candidates.h"
#include "ella/perception/voxel_layout.h"

namespace ella::client {

namespace v1 = ::ella::memory::v1;

/// One frame's voxel delta as an IntegrateVoxels request.
v1::IntegrateVoxelsRequest IntegrateVoxelsRequestOf(const std::string& agent_id,
                                                    const std::string& place,
                                                    const perception::VoxelDelta& delta);

/// A frame's object candidates as one ObserveObjects request at `seconds` (simulation time).
v1::ObserveObjectsRequest ObserveObjectsRequestOf(
    const std::string& agent_id, const std::string& place, int64_t seconds,
    const std::vector<perception::ObjectCandidate>& candidates);

}  // namespace ella::client
