// SpatialStore: queries (places, occupancy, paths, objects, regions).
#include <algorithm>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/validation.h"
#include "ella/base/status_macros.h"
#include "ella/engine/semantic/semantic_store.h"
#include "ella/engine/spatial/spatial_store.h"
#include "spatial/occupancy_render.h"
#include "spatial/path_planner.h"
#include "spatial/region_layer.h"
#include "spatial/spatial_support.h"

namespace ella::engine {
namespace {

/// Coordinates beyond this (1000 km) are certainly mistakes, and would overflow cell indices.
constexpr double kMaxCoordinateM = 1e6;

bool InRange(double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinateM; }

absl::Status ValidateRect(const Rect2& r, absl::string_view field) {
  if (!InRange(r.min_x) || !InRange(r.min_y) || !InRange(r.max_x) || !InRange(r.max_y)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": coordinates must be finite and within 1e6 m"));
  }
  if (r.min_x > r.max_x || r.min_y > r.max_y) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": min must not exceed max"));
  }
  return absl::OkStatus();
}

absl::Status ValidatePoint(const Vec2& p, absl::string_view field) {
  if (!InRange(p.x) || !InRange(p.y)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": coordinates must be finite and within 1e6 m"));
  }
  return absl::OkStatus();
}

/// "min_x,min_y,max_x,max_y" in metres.
std::optional<Rect2> ParseFootprint(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  if (parts.size() != 4) return std::nullopt;
  double v[4];
  for (size_t i = 0; i < 4; ++i) {
    if (!absl::SimpleAtod(parts[i], &v[i])) return std::nullopt;
  }
  const Rect2 r{v[0], v[1], v[2], v[3]};
  if (!ValidateRect(r, "footprint").ok()) return std::nullopt;
  return r;
}

}  // namespace

absl::StatusOr<std::vector<PlaceInfo>> SpatialStore::Places(absl::string_view agent_id) const {
  return ReadSpatial(
      *registry_, agent_id, [&](const SpatialMap& map) -> absl::StatusOr<std::vector<PlaceInfo>> {
        map.mutex().AssertReaderHeld();  // ReadSpatial holds it
        std::vector<PlaceInfo> out;
        for (const auto& [name, place] : map.places()) {
          out.push_back({name, place->volume.voxel_size_m(), place->volume.block_count(),
                         place->volume.voxel_count(), place->occupancy.Stats()});
        }
        return out;
      });
}

absl::StatusOr<uint64_t> SpatialStore::StoredBytes(absl::string_view agent_id) const {
  ASSIGN_OR_RETURN(std::shared_ptr<AgentState> found, registry_->Find(agent_id));
  absl::MutexLock lock(&found->mu);
  return found->spatial_bytes;
}

absl::StatusOr<OccupancyWindow> SpatialStore::Occupancy(absl::string_view agent_id,
                                                        absl::string_view place,
                                                        const std::optional<Rect2>& bounds,
                                                        uint32_t max_side) const {
  if (bounds) {
    RETURN_IF_ERROR(ValidateRect(*bounds, "bounds"));
  }
  if (max_side == 0 || max_side > limits_->max_map_side) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_side: must be 1 to ", limits_->max_map_side, ", got ", max_side));
  }
  return ReadSpatial(
      *registry_, agent_id, [&](const SpatialMap& map) -> absl::StatusOr<OccupancyWindow> {
        map.mutex().AssertReaderHeld();  // ReadSpatial holds it
        ASSIGN_OR_RETURN(const PlaceMap* found, FindPlace(map, place));
        const OccupancyGrid& grid = found->occupancy;
        OccupancyWindow window;
        window.cell_size_m = grid.cell_size_m();
        CellIndex min, max;
        if (bounds) {
          min = grid.CellOf(bounds->min_x, bounds->min_y);
          max = grid.CellOf(bounds->max_x, bounds->max_y);
        } else if (auto known = grid.KnownBounds()) {
          min = known->first, max = known->second;
        } else {
          return window;  // nothing known yet
        }
        const uint64_t w = static_cast<uint64_t>(max.x - min.x) + 1;
        const uint64_t h = static_cast<uint64_t>(max.y - min.y) + 1;
        const uint64_t stride = (std::max(w, h) + max_side - 1) / max_side;
        window.width = static_cast<uint32_t>((w + stride - 1) / stride);
        window.height = static_cast<uint32_t>((h + stride - 1) / stride);
        window.origin_x = min.x * grid.cell_size_m();
        window.origin_y = min.y * grid.cell_size_m();
        window.cell_size_m = grid.cell_size_m() * static_cast<double>(stride);
        window.cells.assign(static_cast<size_t>(window.width) * window.height, CellState::kUnknown);
        window.heights.assign(window.cells.size(), std::nanf(""));
        // Only known cells are visited, so a huge window over a small map stays cheap.
        grid.ForEachKnownCell(min, max, [&](CellIndex c, CellState state, float height) {
          const size_t out = static_cast<size_t>((c.y - min.y) / stride) * window.width +
                             static_cast<size_t>((c.x - min.x) / stride);
          if (state > window.cells[out]) {  // obstacle > free > unknown
            window.cells[out] = state;
            window.heights[out] = height;
          }
        });
        return window;
      });
}

absl::StatusOr<std::string> SpatialStore::RenderOccupancy(
    const OccupancyWindow& window, const std::vector<Vec3>& path,
    const std::vector<Building>& buildings) const {
  if (path.size() > limits_->max_path_points) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "path: ", path.size(), " points exceed the limit of ", limits_->max_path_points));
  }
  for (size_t i = 0; i < path.size(); ++i) {
    if (absl::Status s = ValidatePoint({path[i].x, path[i].y}, absl::StrCat("path[", i, "]"));
        !s.ok()) {
      return s;
    }
  }
  if (buildings.size() > config_->regions.max_buildings) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "buildings: ", buildings.size(), " exceed the limit of ", config_->regions.max_buildings));
  }
  for (size_t i = 0; i < buildings.size(); ++i) {
    RETURN_IF_ERROR(
        ValidateRect(buildings[i].footprint, absl::StrCat("buildings[", i, "].footprint")));
  }
  return RenderOccupancyPng(window, path, buildings);
}

absl::StatusOr<PathResult> SpatialStore::PlanPath(absl::string_view agent_id,
                                                  const PathQuery& query) const {
  RETURN_IF_ERROR(ValidatePoint(query.start, "start"));
  RETURN_IF_ERROR(ValidateRect(query.goal, "goal"));
  if (!(query.heuristic_weight == 0 ||
        (query.heuristic_weight >= 1 && query.heuristic_weight <= 10))) {
    return absl::InvalidArgumentError(
        absl::StrCat("heuristic_weight: 0 (exact A*) or 1 to 10, got ", query.heuristic_weight));
  }
  if (query.previous_path.size() > limits_->max_path_points) {
    return absl::ResourceExhaustedError(absl::StrCat("previous_path: ", query.previous_path.size(),
                                                     " points exceed the limit of ",
                                                     limits_->max_path_points));
  }
  for (size_t i = 0; i < query.previous_path.size(); ++i) {
    RETURN_IF_ERROR(ValidatePoint(query.previous_path[i], absl::StrCat("previous_path[", i, "]")));
  }
  return ReadSpatial(*registry_, agent_id,
                     [&](const SpatialMap& map) -> absl::StatusOr<PathResult> {
                       map.mutex().AssertReaderHeld();  // ReadSpatial holds it
                       ASSIGN_OR_RETURN(const PlaceMap* found, FindPlace(map, query.place));
                       return engine::PlanPath(found->occupancy, config_->planner, query);
                     });
}

absl::StatusOr<SpatialObject> SpatialStore::GetObject(absl::string_view agent_id,
                                                      uint64_t object_id) const {
  return ReadSpatial(
      *registry_, agent_id, [&](const SpatialMap& map) -> absl::StatusOr<SpatialObject> {
        map.mutex().AssertReaderHeld();  // ReadSpatial holds it
        const SpatialObject* o = map.objects().Find(object_id);
        if (o == nullptr) {
          return absl::NotFoundError(
              absl::StrCat("object ", object_id, " of agent \"", agent_id, "\" does not exist"));
        }
        return *o;
      });
}

absl::StatusOr<std::vector<SpatialObject>> SpatialStore::ListObjects(
    absl::string_view agent_id, const ObjectQuery& query) const {
  if (query.near) {
    RETURN_IF_ERROR(ValidateLocation(query.near, "near"));
  }
  if (!std::isfinite(query.radius_m) || query.radius_m < 0) {
    return absl::InvalidArgumentError("radius_m: must be finite and not negative");
  }
  if (query.limit == 0 || query.limit > limits_->max_page_size) {
    return absl::InvalidArgumentError(
        absl::StrCat("limit: must be 1 to ", limits_->max_page_size, ", got ", query.limit));
  }
  RETURN_IF_ERROR(ValidateStringList(query.tags, *limits_, "tags"));
  return ReadSpatial(*registry_, agent_id,
                     [&](const SpatialMap& map) -> absl::StatusOr<std::vector<SpatialObject>> {
                       map.mutex().AssertReaderHeld();  // ReadSpatial holds it
                       std::vector<SpatialObject> out;
                       for (const SpatialObject* o : map.objects().Query(query)) {
                         out.push_back(*o);
                         if (!query.include_points) out.back().points.clear();
                       }
                       return out;
                     });
}

absl::StatusOr<std::vector<Building>> SpatialStore::BuildingsFromSemantic(
    absl::string_view agent_id) const {
  std::vector<Building> out;
  std::string token;
  do {
    ASSIGN_OR_RETURN(NodePage page, semantic_->ListNodes(agent_id, {"building", "place"},
                                                         limits_->max_page_size, token));
    for (const SemanticNode& node : page.nodes) {
      if (!node.location) continue;
      auto attribute = node.attributes.find("footprint");
      std::optional<Rect2> footprint =
          attribute == node.attributes.end() ? std::nullopt : ParseFootprint(attribute->second);
      if (!footprint) {
        const double half = config_->regions.default_footprint_m / 2;
        footprint = Rect2{node.location->x - half, node.location->y - half, node.location->x + half,
                          node.location->y + half};
      }
      out.push_back({node.name, *footprint});
    }
    token = page.next_page_token;
  } while (!token.empty());
  return out;
}

absl::StatusOr<RegionsResult> SpatialStore::Regions(absl::string_view agent_id,
                                                    absl::string_view place,
                                                    std::vector<Building> buildings) const {
  for (size_t i = 0; i < buildings.size(); ++i) {
    const std::string field = absl::StrCat("buildings[", i, "]");
    if (buildings[i].name.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".name: empty"));
    }
    RETURN_IF_ERROR(
        ValidateString(buildings[i].name, limits_->max_short_string_bytes, field + ".name"));
    RETURN_IF_ERROR(ValidateRect(buildings[i].footprint, field + ".footprint"));
  }
  const bool from_memory = buildings.empty();
  if (from_memory) {
    ASSIGN_OR_RETURN(std::vector<Building> known, BuildingsFromSemantic(agent_id));
    buildings = std::move(known);
  }
  return ReadSpatial(
      *registry_, agent_id, [&](const SpatialMap& map) -> absl::StatusOr<RegionsResult> {
        map.mutex().AssertReaderHeld();  // ReadSpatial holds it
        if (from_memory) {
          // Buildings the agent has seen but knows no name for: observed
          // objects tagged "building", named by their id.
          ObjectQuery seen;
          seen.place = std::string(place);
          seen.tags = {"building"};
          seen.limit = UINT32_MAX;
          for (const SpatialObject* o : map.objects().Query(seen)) {
            buildings.push_back({absl::StrCat("building#", o->object_id),
                                 {o->bbox_min.x, o->bbox_min.y, o->bbox_max.x, o->bbox_max.y}});
          }
        }
        // Without a map of the place, buildings cluster by distance alone.
        const OccupancyGrid empty(config_->occupancy);
        absl::StatusOr<const PlaceMap*> found = FindPlace(map, place);
        return ComputeRegions(found.ok() ? (*found)->occupancy : empty, config_->regions,
                              std::move(buildings));
      });
}

}  // namespace ella::engine
