#include "spatial_memory_service.h"

#include "absl/strings/str_cat.h"
#include "ella/base/status_macros.h"
#include "ella/server/proto_convert.h"
#include "ella/server/spatial_convert.h"
#include "reactor_util.h"

namespace ella::server {
namespace {

constexpr uint32_t kDefaultMapSide = 1024;

}  // namespace

grpc::ServerUnaryReactor* SpatialMemoryService::IntegrateVoxels(
    grpc::CallbackServerContext* context, const v1::IntegrateVoxelsRequest* request,
    v1::IntegrateVoxelsResponse* response) {
  return HandleAgentCall(
      context, auth_, "IntegrateVoxels", request->agent_id(), true, [&]() -> absl::Status {
        if (static_cast<size_t>(request->blocks_size()) >
            engine_->limits().max_voxel_blocks_per_batch) {
          return absl::ResourceExhaustedError(
              absl::StrCat("blocks: ", request->blocks_size(), " blocks exceed the limit of ",
                           engine_->limits().max_voxel_blocks_per_batch));
        }
        ASSIGN_OR_RETURN(perception::VoxelDelta delta, FromProto(*request));
        ASSIGN_OR_RETURN(
            engine::IntegrateStats stats,
            engine_->spatial().IntegrateVoxels(request->agent_id(), request->place(), delta));
        response->set_blocks_written(stats.blocks_written);
        response->set_voxels_added(stats.voxels_added);
        response->set_cells_changed(stats.cells_changed);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::ObserveObjects(
    grpc::CallbackServerContext* context, const v1::ObserveObjectsRequest* request,
    v1::ObserveObjectsResponse* response) {
  return HandleAgentCall(
      context, auth_, "ObserveObjects", request->agent_id(), true, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::TimeMicros time, FromTimestamp(request->time(), "time"));
        ASSIGN_OR_RETURN(std::vector<engine::ObjectObservation> observations, FromProto(*request));
        ASSIGN_OR_RETURN(auto updates,
                         engine_->spatial().ObserveObjects(request->agent_id(), request->place(),
                                                           time, observations));
        for (const engine::ObjectUpdate& u : updates) {
          v1::ObjectUpdate* out = response->add_updates();
          out->set_object_id(u.object_id);
          out->set_merged(u.merged);
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::ListPlaces(grpc::CallbackServerContext* context,
                                                           const v1::ListPlacesRequest* request,
                                                           v1::ListPlacesResponse* response) {
  return HandleAgentCall(
      context, auth_, "ListPlaces", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(auto places, engine_->spatial().Places(request->agent_id()));
        for (const engine::PlaceInfo& p : places) ToProto(p, *response->add_places());
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::GetOccupancyMap(
    grpc::CallbackServerContext* context, const v1::GetOccupancyMapRequest* request,
    v1::GetOccupancyMapResponse* response) {
  return HandleAgentCall(
      context, auth_, "GetOccupancyMap", request->agent_id(), false, [&]() -> absl::Status {
        engine::SpatialStore& spatial = engine_->spatial();
        std::optional<engine::Rect2> bounds;
        if (request->has_bounds()) bounds = FromProto(request->bounds());
        const uint32_t max_side = request->max_side() == 0 ? kDefaultMapSide : request->max_side();
        ASSIGN_OR_RETURN(
            engine::OccupancyWindow window,
            spatial.Occupancy(request->agent_id(), request->place(), bounds, max_side));
        response->set_origin_x(window.origin_x);
        response->set_origin_y(window.origin_y);
        response->set_cell_size_m(window.cell_size_m);
        response->set_width(window.width);
        response->set_height(window.height);
        if (request->include_cells()) {
          std::string* cells = response->mutable_cells();
          cells->resize(window.cells.size());
          for (size_t i = 0; i < window.cells.size(); ++i) {
            (*cells)[i] = static_cast<char>(window.cells[i]);
          }
          response->mutable_heights()->Add(window.heights.begin(), window.heights.end());
        }
        if (request->render_png()) {
          std::vector<engine::Vec3> path;
          for (const v1::Vec3& p : request->path()) path.push_back({p.x(), p.y(), p.z()});
          ASSIGN_OR_RETURN(std::string png,
                           spatial.RenderOccupancy(window, path, FromProto(request->buildings())));
          response->set_png(std::move(png));
        }
        ASSIGN_OR_RETURN(auto places, spatial.Places(request->agent_id()));
        for (const engine::PlaceInfo& p : places) {
          if (p.place != request->place()) continue;
          response->set_known_cells(p.occupancy.known_cells);
          response->set_free_cells(p.occupancy.free_cells);
          response->set_obstacle_cells(p.occupancy.obstacle_cells);
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::PlanPath(grpc::CallbackServerContext* context,
                                                         const v1::PlanPathRequest* request,
                                                         v1::PlanPathResponse* response) {
  return HandleAgentCall(
      context, auth_, "PlanPath", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::PathResult path,
                         engine_->spatial().PlanPath(request->agent_id(), FromProto(*request)));
        ToProto(path, *response);
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::GetObject(grpc::CallbackServerContext* context,
                                                          const v1::GetObjectRequest* request,
                                                          v1::GetObjectResponse* response) {
  return HandleAgentCall(
      context, auth_, "GetObject", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(engine::SpatialObject object,
                         engine_->spatial().GetObject(request->agent_id(), request->object_id()));
        ToProto(object, request->include_points(), *response->mutable_object());
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::ListObjects(grpc::CallbackServerContext* context,
                                                            const v1::ListObjectsRequest* request,
                                                            v1::ListObjectsResponse* response) {
  return HandleAgentCall(
      context, auth_, "ListObjects", request->agent_id(), false, [&]() -> absl::Status {
        const engine::ObjectQuery query = FromProto(*request);
        ASSIGN_OR_RETURN(auto objects, engine_->spatial().ListObjects(request->agent_id(), query));
        for (const engine::SpatialObject& o : objects) {
          ToProto(o, query.include_points, *response->add_objects());
        }
        return absl::OkStatus();
      });
}

grpc::ServerUnaryReactor* SpatialMemoryService::GetRegions(grpc::CallbackServerContext* context,
                                                           const v1::GetRegionsRequest* request,
                                                           v1::GetRegionsResponse* response) {
  return HandleAgentCall(
      context, auth_, "GetRegions", request->agent_id(), false, [&]() -> absl::Status {
        ASSIGN_OR_RETURN(auto regions,
                         engine_->spatial().Regions(request->agent_id(), request->place(),
                                                    FromProto(request->buildings())));
        for (const engine::Region& r : regions.regions) {
          v1::Region* out = response->add_regions();
          out->set_region_id(r.region_id);
          out->mutable_buildings()->Add(r.buildings.begin(), r.buildings.end());
          out->set_center_x(r.center.x);
          out->set_center_y(r.center.y);
        }
        for (const engine::Building& b : regions.buildings) {
          v1::Building* out = response->add_buildings();
          out->set_name(b.name);
          ToProto(b.footprint, *out->mutable_footprint());
        }
        response->set_gvd_points(regions.gvd_points);
        return absl::OkStatus();
      });
}

}  // namespace ella::server
