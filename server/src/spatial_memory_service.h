#pragma once

#include "authorizer.h"
#include "ella/engine/engine.h"
#include "ella/memory/v1/spatial_memory.grpc.pb.h"

namespace ella::server {

/// ella.memory.v1.SpatialMemory: translates and delegates to engine::SpatialStore.
class SpatialMemoryService final : public ella::memory::v1::SpatialMemory::CallbackService {
 public:
  SpatialMemoryService(engine::Engine* engine, const Authorizer* auth)
      : engine_(engine), auth_(auth) {}

#define ELLA_SPATIAL_RPC(Method, Request, Response)                          \
  grpc::ServerUnaryReactor* Method(grpc::CallbackServerContext* context,     \
                                   const ella::memory::v1::Request* request, \
                                   ella::memory::v1::Response* response) override;
  ELLA_SPATIAL_RPC(IntegrateVoxels, IntegrateVoxelsRequest, IntegrateVoxelsResponse)
  ELLA_SPATIAL_RPC(ObserveObjects, ObserveObjectsRequest, ObserveObjectsResponse)
  ELLA_SPATIAL_RPC(ListPlaces, ListPlacesRequest, ListPlacesResponse)
  ELLA_SPATIAL_RPC(GetOccupancyMap, GetOccupancyMapRequest, GetOccupancyMapResponse)
  ELLA_SPATIAL_RPC(PlanPath, PlanPathRequest, PlanPathResponse)
  ELLA_SPATIAL_RPC(GetObject, GetObjectRequest, GetObjectResponse)
  ELLA_SPATIAL_RPC(ListObjects, ListObjectsRequest, ListObjectsResponse)
  ELLA_SPATIAL_RPC(GetRegions, GetRegionsRequest, GetRegionsResponse)
#undef ELLA_SPATIAL_RPC

 private:
  engine::Engine* engine_;
  const Authorizer* auth_;
};

}  // namespace ella::server
