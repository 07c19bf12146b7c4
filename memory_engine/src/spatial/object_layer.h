#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "ella/engine/spatial/spatial_types.h"
#include "spatial/voxel_mask_set.h"

namespace ella::engine {

/// One agent's object layer (paper section 4.1.1): objects with their point sets, and the
/// association of new observations with them. A static observation merges into the object of
/// the same tag and place whose points it overlaps most (at least min_overlap of its points
/// within one voxel of the object's) if their features are similar (min_static_visual); a
/// dynamic one (agents, vehicles: they move between 1 FPS frames) into the same-tag object it
/// resembles most (min_dynamic_visual), wherever it is. Not thread-safe: the spatial store
/// locks.
class ObjectLayer {
 public:
  explicit ObjectLayer(const ObjectLayerConfig& config) : config_(config) {}

  bool IsDynamic(const ObjectObservation& observation) const {
    return observation.dynamic || config_.dynamic_tags.contains(observation.tag);
  }

  /// The object the observation merges into, looking at `staged` (objects changed earlier in
  /// the same batch) before the stored ones.
  std::optional<uint64_t> Match(const std::string& place, const ObjectObservation& observation,
                                const std::map<uint64_t, SpatialObject>& staged) const;

  /// `existing` with the observation merged in (or a new object when existing is null).
  SpatialObject Merge(const SpatialObject* existing, uint64_t object_id, const std::string& place,
                      const ObjectObservation& observation, TimeMicros time) const;

  void Put(SpatialObject object);
  const SpatialObject* Find(uint64_t object_id) const;
  std::vector<const SpatialObject*> Query(const ObjectQuery& query) const;
  size_t size() const { return objects_.size(); }

 private:
  struct Entry {
    SpatialObject object;
    VoxelMaskSet voxels;  ///< the voxels of the points
  };
  VoxelMaskSet VoxelSet(const std::vector<Vec3>& points) const;
  /// Share of the observation's points within one voxel of `voxels`, the voxel set of
  /// `object`'s points (estimated from at most 512 of them); any value below min_overlap stands
  /// for "too little".
  double Overlap(const ObjectObservation& observation, const SpatialObject& object,
                 const VoxelMaskSet& voxels) const;

  /// What a match requires to be equal: dynamic, tag, place.
  using Kind = std::tuple<bool, std::string, std::string>;
  static Kind KindOf(const SpatialObject& o) { return {o.dynamic, o.tag, o.place}; }

  ObjectLayerConfig config_;
  std::map<uint64_t, Entry> objects_;
  /// The entries of each kind by ascending id (map nodes do not move): an observation is
  /// compared with its own kind only, not with every object the agent has seen.
  std::map<Kind, std::vector<std::pair<uint64_t, const Entry*>>> by_kind_;
};

/// Centroid and bounding box from the object's points.
void SummarizePoints(SpatialObject& object);
double FeatureCosine(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace ella::engine
