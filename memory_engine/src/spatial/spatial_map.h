#pragma once

#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "core/agent_state.h"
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
/// Locking (FamilyState): readers hold mutex() shared for a whole query; writers hold the
/// agent's mutex and then mutex() exclusively around their RocksDB write and the in-memory
/// update.
class SpatialMap : public FamilyState {
 public:
  explicit SpatialMap(const ObjectLayerConfig& object_config) : objects_(object_config) {}

  // ---- Readers (shared lock) and writers (exclusive lock).
  /// Every place's map, by name.
  const std::map<std::string, std::unique_ptr<PlaceMap>, std::less<>>& places() const
      ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return places_;
  }
  /// The place's map; null when it has no volume grid yet.
  const PlaceMap* FindPlace(absl::string_view name) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  const ObjectLayer& objects() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return objects_; }
  /// The ids the next new place and object get.
  uint32_t next_place_id() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return next_place_id_; }
  uint64_t next_object_id() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return next_object_id_; }

  // ---- Writers.
  PlaceMap* FindMutablePlace(absl::string_view name) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void AddPlace(std::string name, std::unique_ptr<PlaceMap> place)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    places_[std::move(name)] = std::move(place);
  }
  ObjectLayer& mutable_objects() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return objects_; }
  void set_next_place_id(uint32_t id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { next_place_id_ = id; }
  void set_next_object_id(uint64_t id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { next_object_id_ = id; }

 private:
  std::map<std::string, std::unique_ptr<PlaceMap>, std::less<>> places_ ABSL_GUARDED_BY(mu_);
  ObjectLayer objects_ ABSL_GUARDED_BY(mu_);
  uint32_t next_place_id_ ABSL_GUARDED_BY(mu_) = 1;
  uint64_t next_object_id_ ABSL_GUARDED_BY(mu_) = 1;
};

inline const PlaceMap* SpatialMap::FindPlace(absl::string_view name) const {
  auto it = places_.find(name);
  return it == places_.end() ? nullptr : it->second.get();
}

inline PlaceMap* SpatialMap::FindMutablePlace(absl::string_view name) {
  auto it = places_.find(name);
  return it == places_.end() ? nullptr : it->second.get();
}

/// The agent's spatial map.
inline SpatialMap& MapOf(const AgentState& agent) {
  return static_cast<SpatialMap&>(*agent.spatial);
}

}  // namespace ella::engine
