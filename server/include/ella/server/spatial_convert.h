#pragma once

// Translation between ella.memory.v1 spatial memory messages and the engine's types.
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/spatial/spatial_store.h"
#include "ella/engine/spatial/spatial_types.h"
#include "ella/memory/v1/spatial_memory.pb.h"
#include "ella/perception/voxel_layout.h"

namespace ella::server {

namespace v1 = ::ella::memory::v1;

absl::StatusOr<perception::VoxelDelta> FromProto(const v1::IntegrateVoxelsRequest& request);
absl::StatusOr<std::vector<engine::ObjectObservation>> FromProto(
    const v1::ObserveObjectsRequest& request);
engine::Rect2 FromProto(const v1::Rect& rect);
void ToProto(const engine::Rect2& rect, v1::Rect& out);
void ToProto(const engine::PlaceInfo& place, v1::Place& out);
void ToProto(const engine::SpatialObject& object, bool include_points, v1::SpatialObject& out);
void ToProto(const engine::PathResult& path, v1::PlanPathResponse& out);
engine::PathQuery FromProto(const v1::PlanPathRequest& request);
engine::ObjectQuery FromProto(const v1::ListObjectsRequest& request);
std::vector<engine::Building> FromProto(
    const google::protobuf::RepeatedPtrField<v1::Building>& buildings);

}  // namespace ella::server
