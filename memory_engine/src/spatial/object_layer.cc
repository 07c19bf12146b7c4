#include "spatial/object_layer.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ella::engine {
namespace {

std::array<int64_t, 3> VoxelOf(const Vec3& p, double voxel) {
  return {static_cast<int64_t>(std::floor(p.x / voxel)),
          static_cast<int64_t>(std::floor(p.y / voxel)),
          static_cast<int64_t>(std::floor(p.z / voxel))};
}

struct Box {
  Vec3 lo, hi;
};

Box BoundsOf(const std::vector<Vec3>& points) {
  Box b{points.front(), points.front()};
  for (const Vec3& p : points) {
    b.lo = {std::min(b.lo.x, p.x), std::min(b.lo.y, p.y), std::min(b.lo.z, p.z)};
    b.hi = {std::max(b.hi.x, p.x), std::max(b.hi.y, p.y), std::max(b.hi.z, p.z)};
  }
  return b;
}

bool BoxesTouch(const SpatialObject& o, const Box& b, double slack) {
  return b.lo.x <= o.bbox_max.x + slack && b.hi.x >= o.bbox_min.x - slack &&
         b.lo.y <= o.bbox_max.y + slack && b.hi.y >= o.bbox_min.y - slack &&
         b.lo.z <= o.bbox_max.z + slack && b.hi.z >= o.bbox_min.z - slack;
}

std::vector<float> Normalized(std::vector<float> v) {
  double norm = 0;
  for (float x : v) norm += static_cast<double>(x) * x;
  if (norm > 0) {
    const float inv = static_cast<float>(1.0 / std::sqrt(norm));
    for (float& x : v) x *= inv;
  }
  return v;
}

}  // namespace

double FeatureCosine(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size() || a.empty()) return 0.0;
  double dot = 0, na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    na += static_cast<double>(a[i]) * a[i];
    nb += static_cast<double>(b[i]) * b[i];
  }
  return na > 0 && nb > 0 ? dot / std::sqrt(na * nb) : 0.0;
}

void SummarizePoints(SpatialObject& o) {
  if (o.points.empty()) return;
  Vec3 sum;
  for (const Vec3& p : o.points) sum = {sum.x + p.x, sum.y + p.y, sum.z + p.z};
  const double n = static_cast<double>(o.points.size());
  o.centroid = {sum.x / n, sum.y / n, sum.z / n};
  const Box box = BoundsOf(o.points);
  o.bbox_min = box.lo;
  o.bbox_max = box.hi;
}

VoxelMaskSet ObjectLayer::VoxelSet(const std::vector<Vec3>& points) const {
  VoxelMaskSet voxels(points.size());
  for (const Vec3& p : points) {
    const auto v = VoxelOf(p, config_.voxel_size_m);
    voxels.Insert(v[0], v[1], v[2]);
  }
  return voxels;
}

double ObjectLayer::Overlap(const ObjectObservation& observation, const SpatialObject& object,
                            const VoxelMaskSet& voxels) const {
  // The share is estimated from at most kOverlapSamples evenly spaced points: an observation of
  // a building has thousands, and the exact share of each against every nearby building was
  // an eighth of a walking community's memory-server time.
  constexpr size_t kOverlapSamples = 512;
  const size_t n = observation.points.size();
  if (n == 0) return 0.0;
  const size_t stride = (n + kOverlapSamples - 1) / kOverlapSamples;
  const size_t samples = (n + stride - 1) / stride;
  // Below min_overlap the value no longer matters (no merge): stop once it cannot be reached.
  const double needed = config_.min_overlap * static_cast<double>(samples);
  // The voxels of the object's box: floor(p / voxel) grows with p, so every point's voxel lies
  // within them, and a point more than one voxel outside them has no neighbour in the set.
  // Most points of an observation that only touches the object's box end here, without a
  // lookup.
  const auto lo = VoxelOf(object.bbox_min, config_.voxel_size_m);
  const auto hi = VoxelOf(object.bbox_max, config_.voxel_size_m);
  size_t near = 0, seen = 0;
  for (size_t i = 0; i < n; i += stride, ++seen) {
    if (static_cast<double>(near + (samples - seen)) < needed) break;
    const auto v = VoxelOf(observation.points[i], config_.voxel_size_m);
    bool outside = false;
    for (int axis = 0; axis < 3; ++axis) {
      outside |= v[axis] < lo[axis] - 1 || v[axis] > hi[axis] + 1;
    }
    if (outside) continue;
    near += voxels.AnyWithinOne(v[0], v[1], v[2]);
  }
  return static_cast<double>(near) / static_cast<double>(samples);
}

std::optional<uint64_t> ObjectLayer::Match(const std::string& place,
                                           const ObjectObservation& observation,
                                           const std::map<uint64_t, SpatialObject>& staged) const {
  const bool dynamic = IsDynamic(observation);
  const std::optional<Box> seen =
      observation.points.empty() ? std::nullopt : std::optional<Box>(BoundsOf(observation.points));
  std::optional<uint64_t> best;
  double best_score = -1.0;
  const auto consider = [&](const SpatialObject& o, const VoxelMaskSet* voxels) {
    if (o.dynamic != dynamic || o.tag != observation.tag || o.place != place) return;
    // The box test first: it is cheap and rules out almost every static object of the town.
    if (!dynamic && (!seen || !BoxesTouch(o, *seen, config_.voxel_size_m))) return;
    const double visual = FeatureCosine(o.feature, observation.feature);
    double score = visual;
    if (dynamic) {
      if (visual < config_.min_dynamic_visual) return;
    } else {
      if (visual < config_.min_static_visual) return;
      if (1.0 + visual <= best_score) return;  // even a full overlap would not win
      VoxelMaskSet own;
      if (voxels == nullptr) own = VoxelSet(o.points), voxels = &own;
      const double overlap = Overlap(observation, o, *voxels);
      if (overlap < config_.min_overlap) return;
      score = overlap + visual;  // ConceptGraphs: geometric plus semantic similarity
    }
    if (score > best_score) best_score = score, best = o.object_id;
  };
  for (const auto& [id, o] : staged) consider(o, nullptr);
  const auto kind = by_kind_.find({dynamic, observation.tag, place});
  if (kind == by_kind_.end()) return best;
  for (const auto& [id, entry] : kind->second) {
    if (!staged.contains(id)) consider(entry->object, &entry->voxels);
  }
  return best;
}

SpatialObject ObjectLayer::Merge(const SpatialObject* existing, uint64_t object_id,
                                 const std::string& place, const ObjectObservation& observation,
                                 TimeMicros time) const {
  SpatialObject o;
  if (existing == nullptr) {
    o.object_id = object_id;
    o.place = place;
    o.tag = observation.tag;
    o.dynamic = IsDynamic(observation);
    o.feature = Normalized(observation.feature);
    o.first_seen = o.last_seen = time;
    o.observations = 1;
    o.points = observation.points;
  } else {
    o = *existing;
    // Features average over observations (ConceptGraphs), points union for static objects; a
    // dynamic object is where it was seen last.
    std::vector<float> mean(o.feature.size());
    for (size_t i = 0; i < mean.size(); ++i) {
      mean[i] = o.feature[i] * static_cast<float>(o.observations) + observation.feature[i];
    }
    o.feature = Normalized(std::move(mean));
    ++o.observations;
    o.first_seen = std::min(o.first_seen, time);
    o.last_seen = std::max(o.last_seen, time);
    if (o.dynamic) {
      o.points = observation.points;
    } else {
      const VoxelMaskSet have = VoxelSet(o.points);
      for (const Vec3& p : observation.points) {
        const auto v = VoxelOf(p, config_.voxel_size_m);
        if (!have.Contains(v[0], v[1], v[2])) o.points.push_back(p);
      }
    }
  }
  if (o.points.size() > config_.max_points) {
    const size_t stride = (o.points.size() + config_.max_points - 1) / config_.max_points;
    std::vector<Vec3> thinned;
    for (size_t i = 0; i < o.points.size(); i += stride) thinned.push_back(o.points[i]);
    o.points = std::move(thinned);
  }
  SummarizePoints(o);
  return o;
}

void ObjectLayer::Put(SpatialObject object) {
  SummarizePoints(object);
  const uint64_t id = object.object_id;
  const auto [it, inserted] = objects_.try_emplace(id);
  Entry& e = it->second;
  const Kind kind = KindOf(object);
  const bool moved = !inserted && KindOf(e.object) != kind;
  if (moved) {
    auto& old = by_kind_[KindOf(e.object)];
    old.erase(std::find_if(old.begin(), old.end(), [&](const auto& p) { return p.first == id; }));
  }
  if (inserted || moved) {
    auto& ids = by_kind_[kind];
    const auto at = std::upper_bound(ids.begin(), ids.end(), id,
                                     [](uint64_t v, const auto& p) { return v < p.first; });
    ids.insert(at, {id, &e});
  }
  e.voxels = VoxelSet(object.points);
  e.object = std::move(object);
}

const SpatialObject* ObjectLayer::Find(uint64_t object_id) const {
  auto it = objects_.find(object_id);
  return it == objects_.end() ? nullptr : &it->second.object;
}

std::vector<const SpatialObject*> ObjectLayer::Query(const ObjectQuery& query) const {
  std::vector<std::pair<double, const SpatialObject*>> hits;
  for (const auto& [id, entry] : objects_) {
    const SpatialObject& o = entry.object;
    if (query.place && o.place != *query.place) continue;
    if (!query.tags.empty() &&
        std::find(query.tags.begin(), query.tags.end(), o.tag) == query.tags.end()) {
      continue;
    }
    double distance = 0.0;
    if (query.near) {
      distance = std::sqrt(std::pow(o.centroid.x - query.near->x, 2) +
                           std::pow(o.centroid.y - query.near->y, 2) +
                           std::pow(o.centroid.z - query.near->z, 2));
      if (query.radius_m > 0 && distance > query.radius_m) continue;
    }
    hits.push_back({distance, &o});
  }
  // Nearest first with a point, else by id (map order); stable keeps ids ascending on ties.
  if (query.near) {
    std::stable_sort(hits.begin(), hits.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  std::vector<const SpatialObject*> out;
  for (size_t i = 0; i < hits.size() && out.size() < query.limit; ++i)
    out.push_back(hits[i].second);
  return out;
}

}  // namespace ella::engine
