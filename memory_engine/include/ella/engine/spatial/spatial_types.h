#pragma once

// Values of the spatial memory: the hierarchical scene graph of paper section 4.1.1 (volume
// grid -> occupancy map -> objects -> regions) and navigation on it (paper appendix).
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ella/engine/core/types.h"

namespace ella::engine {

/// The occupancy map derived from a place's volume grid (paper section 4.1.1).
struct OccupancyConfig {
  double cell_size_m = 0.1;      ///< paper: 0.1 m x 0.1 m cells
  int32_t cells_per_block = 5;   ///< paper: 0.5 m x 0.5 m blocks
  double person_height_m = 1.8;  ///< free space above a surface that "can accommodate a person"
  double max_step_m = 0.5;  ///< paper: obstacle when the height differs from a neighbour's by more
};

/// A* on the occupancy map (paper appendix, "Navigation").
struct PlannerConfig {
  double free_cost = 1.0;           ///< paper: known non-obstacle cells weigh 1
  double unknown_cost = 5.0;        ///< paper: unknown cells weigh 5
  double obstacle_penalty = 100.0;  ///< paper: +100/d at a distance of d cells from an obstacle
  /// The distance transform saturates here (cells); beyond, the penalty stays at 100/255 < 0.4.
  uint32_t max_obstacle_distance_cells = 255;
  double margin_m = 20.0;  ///< the search window extends this far beyond start, goal and map
  uint64_t max_window_cells = 40ull << 20;  ///< ~12 bytes per window cell; 600 m x 600 m fits
  double goal_tolerance_m = 1.0;         ///< cells this close to the goal region count as arrived
  double reuse_start_tolerance_m = 1.0;  ///< the previous path is kept when it passes this close
};

/// Object layer association (paper section 4.1.1; thresholds explained in the README).
struct ObjectLayerConfig {
  double voxel_size_m = 0.05;       ///< the point sets' voxel, as perception's CandidateConfig
  double min_overlap = 0.25;        ///< share of a candidate's points near the object's
  double min_static_visual = 0.6;   ///< feature cosine for a static merge
  double min_dynamic_visual = 0.8;  ///< feature cosine for a dynamic merge, position ignored
  size_t max_points = 4096;         ///< points kept per object
  /// Tags of dynamic classes (agents, vehicles): associated by appearance alone.
  std::set<std::string> dynamic_tags = {"agent", "person", "pedestrian", "vehicle",    "car",
                                        "bus",   "truck",  "bicycle",    "motorcycle", "scooter"};
};

/// Region layer (paper section 4.1.1): GVD by BFS on a coarse grid, spectral clustering.
struct RegionConfig {
  double grid_cell_m = 0.5;               ///< BFS resolution: the occupancy block
  double margin_m = 10.0;                 ///< the grid extends this far beyond the buildings
  double default_footprint_m = 10.0;      ///< side of a building known only by its location
  size_t max_buildings = 2000;            ///< bounds the dense eigenproblem
  uint64_t max_grid_cells = 64ull << 20;  ///< occupancy cells one computation reads (~1 byte each)
};

struct SpatialConfig {
  OccupancyConfig occupancy;
  PlannerConfig planner;
  ObjectLayerConfig objects;
  RegionConfig regions;
};

enum class CellState : uint8_t { kUnknown = 0, kFree = 1, kObstacle = 2 };

/// An axis-aligned rectangle in the world's x-y plane, metres.
struct Rect2 {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

/// A row-major window of the occupancy map; row 0 is the lowest y.
struct OccupancyWindow {
  double origin_x = 0, origin_y = 0;  ///< world position of cell (0, 0)'s lower corner
  double cell_size_m = 0.1;           ///< per output cell (a multiple of the map's with stride)
  uint32_t width = 0, height = 0;
  std::vector<CellState> cells;  ///< the worst state of the cells each output cell covers
  std::vector<float> heights;    ///< standing height of each output cell; NaN when unknown
};

struct OccupancyStats {
  uint64_t known_cells = 0, free_cells = 0, obstacle_cells = 0;
  std::optional<Rect2> bounds;  ///< of the known cells
};

struct Vec2 {
  double x = 0, y = 0;
};

struct PathQuery {
  std::string place;
  Vec2 start;
  Rect2 goal;  ///< a region (a building footprint); a point is a zero-size rectangle
  std::vector<Vec2> previous_path;  ///< kept when still valid (paper appendix)
  /// Weighted A*: the heuristic times this (1 to 10; 0 means 1, exact A*). Above 1 the path
  /// costs at most this times the optimum and usually fewer cells are expanded.
  double heuristic_weight = 0.0;
};

struct PathResult {
  bool found = false;
  std::vector<Vec3> waypoints;  ///< start to goal, cell centres at turns; z = standing height
  double cost = 0.0;            ///< sum of cell weights along the path
  double length_m = 0.0;
  bool reused_previous = false;
  uint64_t expanded = 0;  ///< cells A* expanded
};

struct SpatialObject {
  uint64_t object_id = 0;
  std::string place;
  std::string tag;
  bool dynamic = false;
  Vec3 centroid, bbox_min, bbox_max;
  std::vector<float> feature;
  TimeMicros first_seen = 0, last_seen = 0;
  uint32_t observations = 0;
  std::vector<Vec3> points;  ///< the object's point set (voxel centres of its observations)
};

/// One object candidate as observed: perception's ObjectCandidate plus when.
struct ObjectObservation {
  std::string tag;
  bool dynamic = false;  ///< also dynamic when the tag is one of ObjectLayerConfig::dynamic_tags
  std::vector<Vec3> points;
  std::vector<float> feature;
};

struct ObjectUpdate {
  uint64_t object_id = 0;
  bool merged = false;  ///< into an existing object; false: a new one
};

struct ObjectQuery {
  std::optional<std::string> place;  ///< absent: every place
  std::vector<std::string> tags;     ///< any of; empty: all
  std::optional<Vec3> near;          ///< nearest first, within radius_m
  double radius_m = 0.0;             ///< 0: unbounded
  uint32_t limit = 100;
  bool include_points = false;
};

struct Building {
  std::string name;
  Rect2 footprint;
};

struct Region {
  uint32_t region_id = 0;
  std::vector<std::string> buildings;
  Vec2 center;  ///< mean of the buildings' footprint centres
};

struct RegionsResult {
  std::vector<Region> regions;
  std::vector<Building> buildings;  ///< what was clustered
  uint64_t gvd_points = 0;
};

struct IntegrateStats {
  uint32_t blocks_written = 0;
  uint64_t voxels_added = 0;   ///< voxels observed for the first time
  uint64_t cells_changed = 0;  ///< occupancy cells whose standing height or state changed
};

}  // namespace ella::engine
