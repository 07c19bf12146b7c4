#pragma once

// ella-bench --spatial: one agent walks the streets of a 600 m x 600 m town at 1 frame per
// second; perception integrates each 512 x 512 RGB-D frame into a voxel delta, the engine stores
// it and updates the occupancy map; at the end A* plans across the town and the stored bytes are
// compared with the paper's ~161 MB per agent after 9 hours.
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace ella::tools::bench {

struct SpatialBenchConfig {
  double hours = 9.0;         ///< simulated walking time (the paper's first day)
  double frames_per_s = 1.0;  ///< the paper's perception rate
  double speed_m_s = 1.4;     ///< walking speed
  uint32_t side = 512;        ///< frame side in pixels (the paper's 512 x 512)
  double fov_deg = 90.0;
  std::string work_dir;  ///< data directory parent; a temp dir when empty
  std::string out_dir;   ///< reports and the map PNG
};

struct PlanFigures {
  bool found = false;
  double ms = 0, length_m = 0, cost = 0;
  uint64_t expanded = 0;
};

struct SpatialBenchResult {
  uint64_t frames = 0;
  double walked_m = 0;
  // Per frame, milliseconds on one core.
  double integrate_mean_ms = 0, integrate_p50_ms = 0, integrate_p99_ms = 0;
  double baseline_mean_ms = 0;  ///< the same binning through BackProject + std::unordered_map
  double store_mean_ms = 0, store_p50_ms = 0, store_p99_ms = 0;  ///< engine IntegrateVoxels
  double voxels_per_frame = 0, blocks_per_frame = 0;
  uint64_t voxels = 0, blocks = 0, free_cells = 0, obstacle_cells = 0;
  uint64_t logical_bytes = 0;             ///< keys + values of the agent's spatial records
  uint64_t flushed_bytes = 0;             ///< the data directory after a flush
  uint64_t disk_bytes = 0;                ///< the data directory after a full compaction
  PlanFigures exact_plan, weighted_plan;  ///< A* and weighted A* (w = 2) on the walked map
  double plan_goal_x = 0, plan_goal_y = 0;
  double reload_s = 0;  ///< reopening the engine: rebuilding the occupancy map from RocksDB
};

absl::StatusOr<SpatialBenchResult> RunSpatialBench(const SpatialBenchConfig& config);

/// spatial.md (and map.png, written by the run) in config.out_dir.
absl::Status WriteSpatialReport(const SpatialBenchConfig& config, const SpatialBenchResult& result);

}  // namespace ella::tools::bench
