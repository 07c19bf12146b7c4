#include "ella/server/spatial_convert.h"

#include "absl/strings/str_cat.h"
#include "ella/server/proto_convert.h"

namespace ella::server {

absl::StatusOr<perception::VoxelDelta> FromProto(const v1::IntegrateVoxelsRequest& request) {
  perception::VoxelDelta delta;
  delta.voxel_size_m = request.voxel_size_m();
  delta.blocks.reserve(static_cast<size_t>(request.blocks_size()));
  for (int i = 0; i < request.blocks_size(); ++i) {
    const v1::VoxelBlock& b = request.blocks(i);
    const std::string field = absl::StrCat("blocks[", i, "]");
    if (b.hits_size() != b.indices_size()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".hits: expected ", b.indices_size(),
                                                     " values (one per index), got ",
                                                     b.hits_size()));
    }
    if (!b.colors().empty() && b.colors().size() != 3 * static_cast<size_t>(b.indices_size())) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, ".colors: expected ", 3 * b.indices_size(), " bytes, got ", b.colors().size()));
    }
    perception::BlockDelta out;
    out.block = {b.x(), b.y(), b.z()};
    out.voxels.reserve(static_cast<size_t>(b.indices_size()));
    for (int v = 0; v < b.indices_size(); ++v) {
      if (b.indices(v) >= perception::kVoxelsPerBlock) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".indices[", v, "]: ", b.indices(v),
                                                       " is not below ",
                                                       perception::kVoxelsPerBlock));
      }
      perception::VoxelSample s;
      s.index = static_cast<uint16_t>(b.indices(v));
      s.hits = b.hits(v);
      if (b.colors().empty()) {
        s.r = s.g = s.b = 128;
      } else {
        const auto* rgb = reinterpret_cast<const uint8_t*>(b.colors().data()) + 3 * v;
        s.r = rgb[0], s.g = rgb[1], s.b = rgb[2];
      }
      out.voxels.push_back(s);
    }
    delta.blocks.push_back(std::move(out));
  }
  return delta;
}

absl::StatusOr<std::vector<engine::ObjectObservation>> FromProto(
    const v1::ObserveObjectsRequest& request) {
  std::vector<engine::ObjectObservation> out;
  for (int i = 0; i < request.observations_size(); ++i) {
    const v1::ObjectObservation& o = request.observations(i);
    if (o.points_size() % 3 != 0) {
      return absl::InvalidArgumentError(absl::StrCat("observations[", i,
                                                     "].points: expected x, y, z triples, got ",
                                                     o.points_size(), " values"));
    }
    engine::ObjectObservation obs;
    obs.tag = o.tag();
    obs.dynamic = o.dynamic();
    for (int p = 0; p + 2 < o.points_size(); p += 3) {
      obs.points.push_back({o.points(p), o.points(p + 1), o.points(p + 2)});
    }
    obs.feature.assign(o.feature().begin(), o.feature().end());
    out.push_back(std::move(obs));
  }
  return out;
}

engine::Rect2 FromProto(const v1::Rect& rect) {
  return {rect.min_x(), rect.min_y(), rect.max_x(), rect.max_y()};
}

void ToProto(const engine::Rect2& rect, v1::Rect& out) {
  out.set_min_x(rect.min_x);
  out.set_min_y(rect.min_y);
  out.set_max_x(rect.max_x);
  out.set_max_y(rect.max_y);
}

void ToProto(const engine::PlaceInfo& place, v1::Place& out) {
  out.set_place(place.place);
  out.set_voxel_size_m(place.voxel_size_m);
  out.set_blocks(place.blocks);
  out.set_voxels(place.voxels);
  out.set_known_cells(place.occupancy.known_cells);
  out.set_free_cells(place.occupancy.free_cells);
  out.set_obstacle_cells(place.occupancy.obstacle_cells);
  if (place.occupancy.bounds) ToProto(*place.occupancy.bounds, *out.mutable_bounds());
}

void ToProto(const engine::SpatialObject& object, bool include_points, v1::SpatialObject& out) {
  out.set_object_id(object.object_id);
  out.set_place(object.place);
  out.set_tag(object.tag);
  out.set_dynamic(object.dynamic);
  ToProto(object.centroid, *out.mutable_centroid());
  ToProto(object.bbox_min, *out.mutable_bbox_min());
  ToProto(object.bbox_max, *out.mutable_bbox_max());
  out.mutable_feature()->Add(object.feature.begin(), object.feature.end());
  *out.mutable_first_seen() = ToTimestamp(object.first_seen);
  *out.mutable_last_seen() = ToTimestamp(object.last_seen);
  out.set_observations(object.observations);
  if (include_points) {
    for (const engine::Vec3& p : object.points) {
      out.add_points(static_cast<float>(p.x));
      out.add_points(static_cast<float>(p.y));
      out.add_points(static_cast<float>(p.z));
    }
  }
}

void ToProto(const engine::PathResult& path, v1::PlanPathResponse& out) {
  out.set_found(path.found);
  for (const engine::Vec3& w : path.waypoints) ToProto(w, *out.add_waypoints());
  out.set_cost(path.cost);
  out.set_length_m(path.length_m);
  out.set_reused_previous(path.reused_previous);
  out.set_expanded(path.expanded);
}

engine::PathQuery FromProto(const v1::PlanPathRequest& request) {
  engine::PathQuery q;
  q.place = request.place();
  q.start = {request.start().x(), request.start().y()};
  q.goal = FromProto(request.goal());
  for (const v1::Vec3& p : request.previous_path()) q.previous_path.push_back({p.x(), p.y()});
  q.heuristic_weight = request.heuristic_weight();
  return q;
}

engine::ObjectQuery FromProto(const v1::ListObjectsRequest& request) {
  engine::ObjectQuery q;
  if (request.has_place()) q.place = request.place();
  q.tags.assign(request.tags().begin(), request.tags().end());
  q.near = FromProto(request.has_near(), request.near());
  q.radius_m = request.radius_m();
  q.limit = request.limit() == 0 ? 100 : request.limit();
  q.include_points = request.include_points();
  return q;
}

std::vector<engine::Building> FromProto(
    const google::protobuf::RepeatedPtrField<v1::Building>& buildings) {
  std::vector<engine::Building> out;
  for (const v1::Building& b : buildings) out.push_back({b.name(), FromProto(b.footprint())});
  return out;
}

}  // namespace ella::server
