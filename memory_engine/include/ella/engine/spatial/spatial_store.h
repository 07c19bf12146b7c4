#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ella/engine/core/limits.h"
#include "ella/engine/spatial/spatial_types.h"
#include "ella/perception/voxel_layout.h"

namespace ella::engine {

class AgentRegistry;
class FamilyState;
class RocksStorage;
class SemanticStore;
struct AgentState;

/// One place's volume grid and occupancy map, as reported.
struct PlaceInfo {
  std::string place;  ///< "" is open space (the town)
  double voxel_size_m = 0.0;
  uint64_t blocks = 0;
  uint64_t voxels = 0;
  OccupancyStats occupancy;
};

/// Spatial memory (paper section 4.1.1): per agent and place a volume grid of hashed voxel
/// blocks in RocksDB's spatial family, the occupancy map derived from it, the object layer and
/// the region layer; A* navigation on the occupancy map. The volume grid and objects are the
/// source of truth; occupancy is rebuilt from them at start-up.
class SpatialStore {
 public:
  SpatialStore(RocksStorage* storage, const AgentRegistry* registry, const EngineLimits* limits,
               const SpatialConfig* config, const SemanticStore* semantic);
  ~SpatialStore();

  /// A new agent's empty spatial map (AgentRegistry's factory for this family).
  static std::unique_ptr<FamilyState> NewAgentState(const SpatialConfig& config);

  /// Builds every agent's grids and objects from RocksDB (at start-up, before serving).
  absl::Status Load();
  /// Builds one agent's grids and objects from RocksDB (Load, and an agent being imported).
  absl::Status LoadMap(AgentState& state);

  /// Adds a frame's voxel delta to the place's volume grid (created by the first delta, which
  /// fixes its voxel size) and updates the occupancy map; one WriteBatch.
  absl::StatusOr<IntegrateStats> IntegrateVoxels(absl::string_view agent_id,
                                                 absl::string_view place,
                                                 const perception::VoxelDelta& delta);

  /// Associates object observations with the agent's objects; one WriteBatch.
  absl::StatusOr<std::vector<ObjectUpdate>> ObserveObjects(
      absl::string_view agent_id, absl::string_view place, TimeMicros time,
      const std::vector<ObjectObservation>& observations);

  absl::StatusOr<std::vector<PlaceInfo>> Places(absl::string_view agent_id) const;
  /// Bytes of the agent's spatial records in RocksDB (keys and values, before compression).
  absl::StatusOr<uint64_t> StoredBytes(absl::string_view agent_id) const;

  /// The occupancy map over `bounds` (default: the known cells), thinned by a whole stride so
  /// that neither side exceeds max_side cells.
  absl::StatusOr<OccupancyWindow> Occupancy(absl::string_view agent_id, absl::string_view place,
                                            const std::optional<Rect2>& bounds,
                                            uint32_t max_side) const;

  /// A PNG of a window coloured like the paper's coverage figure (explored red, obstacles and
  /// buildings white, unknown black, the path green).
  absl::StatusOr<std::string> RenderOccupancy(const OccupancyWindow& window,
                                              const std::vector<Vec3>& path,
                                              const std::vector<Building>& buildings) const;

  absl::StatusOr<PathResult> PlanPath(absl::string_view agent_id, const PathQuery& query) const;

  absl::StatusOr<SpatialObject> GetObject(absl::string_view agent_id, uint64_t object_id) const;
  absl::StatusOr<std::vector<SpatialObject>> ListObjects(absl::string_view agent_id,
                                                         const ObjectQuery& query) const;

  /// Regions of the given buildings, or when none are given of the agent's semantic nodes of
  /// type "building" or "place" that have a location (footprint from their "footprint"
  /// attribute "min_x,min_y,max_x,max_y", else a default_footprint_m square around it) plus the
  /// place's observed objects tagged "building" (footprint: their bounding box, name
  /// "building#<object id>").
  absl::StatusOr<RegionsResult> Regions(absl::string_view agent_id, absl::string_view place,
                                        std::vector<Building> buildings) const;

  const SpatialConfig& config() const { return *config_; }

 private:
  absl::StatusOr<std::vector<Building>> BuildingsFromSemantic(absl::string_view agent_id) const;

  RocksStorage* storage_;
  const AgentRegistry* registry_;
  const EngineLimits* limits_;
  const SpatialConfig* config_;
  const SemanticStore* semantic_;
};

}  // namespace ella::engine
