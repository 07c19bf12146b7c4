#pragma once

#include <map>
#include <memory>
#include <shared_mutex>
#include <string>

#include "spatial/object_layer.h"
#include "spatial/occupancy_grid.h"
#include "spatial/volume_grid.h"

namespace ella::engine {

/// One place's volume grid and the occupancy map derived from it.
struct PlaceMap {
  PlaceMap(uint32_t id, double voxel_size_m, const OccupancyConfig& occupancy_config)
      : place_id(id), volume(voxel_size_m), occupancy(occupancy_config) {}
  uint32_t place_id;
  VolumeGrid volume;
  OccupancyGrid occupancy;
};

/// One agent's spatial memory in memory, rebuilt from RocksDB at start-up.
/// Locking: readers hold mutex() shared for a whole query; writers hold the agent's mutex and
/// then mutex() exclusively around their RocksDB write and the in-memory update.
class SpatialMap {
 public:
  explicit SpatialMap(const ObjectLayerConfig& object_config) : objects(object_config) {}

  std::shared_mutex& mutex() const { return mu_; }
  bool dropped() const { return dropped_; }
  void MarkDropped() { dropped_ = true; }

  std::map<std::string, std::unique_ptr<PlaceMap>, std::less<>> places;
  ObjectLayer objects;
  uint32_t next_place_id = 1;
  uint64_t next_object_id = 1;

 private:
  bool dropped_ = false;
  mutable std::shared_mutex mu_;
};

}  // namespace ella::engine
