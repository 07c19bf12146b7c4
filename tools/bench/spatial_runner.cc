#include "spatial_runner.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "bench_util.h"
#include "ella/base/status_macros.h"
#include "ella/engine/engine.h"
#include "ella/perception/point_cloud.h"
#include "ella/perception/volume_integrator.h"
#include "street_town.h"

namespace ella::tools::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr char kSpatialAgent[] = "walker";
constexpr double kEyeHeightM = 1.5;
constexpr double kLookAheadM = 8.0;  ///< the camera looks at the street this far ahead
constexpr double kRenderRangeM = 60.0;
constexpr size_t kBaselineEvery = 50;   ///< frames between runs of the unordered_map baseline
constexpr double kTourLengthM = 14400;  ///< every street of the town once
constexpr double kWeightedAStar = 2.0;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0 : sum / static_cast<double>(v.size());
}

/// Positions along the tour at one frame's walk apart, with the heading, repeating the tour.
struct Walker {
  explicit Walker(std::vector<Eigen::Vector2d> tour) : points(std::move(tour)) {}
  /// Advances by `step` metres; returns the position and the walking direction.
  std::pair<Eigen::Vector2d, Eigen::Vector2d> Advance(double step) {
    while (true) {
      const Eigen::Vector2d a = points[leg % points.size()], b = points[(leg + 1) % points.size()];
      const double len = (b - a).norm();
      if (len > 1e-9 && along + step <= len) {
        along += step;
        return {a + (b - a) * (along / len), (b - a) / len};
      }
      step -= std::max(0.0, len - along);
      along = 0;
      ++leg;
    }
  }
  std::vector<Eigen::Vector2d> points;
  size_t leg = 0;
  double along = 0;
};

}  // namespace

absl::StatusOr<SpatialBenchResult> RunSpatialBench(const SpatialBenchConfig& config) {
  namespace fs = std::filesystem;
  const std::string root =
      config.work_dir.empty()
          ? (fs::temp_directory_path() / absl::StrCat("ella-spatial-", ::getpid())).string()
          : config.work_dir;
  fs::remove_all(root);
  fs::create_directories(root);
  engine::Engine::Config engine_config;
  engine_config.data_dir = root + "/db";
  absl::StatusOr<std::unique_ptr<engine::Engine>> opened = engine::Engine::Open(engine_config);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<engine::Engine> engine = *std::move(opened);
  engine::AgentSpec spec;
  spec.agent_id = kSpatialAgent;
  if (auto created = engine->agents().Create(spec, 0); !created.ok()) return created.status();

  StreetTown town({});
  Walker walker(town.Tour());
  perception::VolumeIntegrator::Config integrator_config;  // 0.1 m, 30 m depth bound
  perception::VolumeIntegrator integrator(integrator_config);
  SpatialBenchResult result;
  const auto frames = static_cast<uint64_t>(config.hours * 3600 * config.frames_per_s);
  const double step = config.speed_m_s / config.frames_per_s;
  std::vector<double> integrate_ms, store_ms, baseline_ms;
  double voxels = 0, blocks = 0;
  for (uint64_t f = 0; f < frames; ++f) {
    const auto [position, heading] = walker.Advance(step);
    const Eigen::Vector3d eye(position.x(), position.y(), kEyeHeightM);
    const Eigen::Vector3d target(position.x() + kLookAheadM * heading.x(),
                                 position.y() + kLookAheadM * heading.y(), 0.5);
    const perception::RgbdFrame frame =
        town.Render(eye, target, config.side, config.fov_deg, kRenderRangeM);
    Clock::time_point t0 = Clock::now();
    absl::StatusOr<perception::VoxelDelta> delta = integrator.Integrate(frame);
    integrate_ms.push_back(Ms(Clock::now() - t0));
    if (!delta.ok()) return delta.status();
    if (f % kBaselineEvery == 0) {
      t0 = Clock::now();
      ASSIGN_OR_RETURN(perception::PointCloud cloud,
                       perception::BackProject(frame, integrator_config.depth));
      const perception::PointCloud binned =
          perception::DownsampleToVoxels(cloud, integrator_config.voxel_size_m);
      baseline_ms.push_back(Ms(Clock::now() - t0));
      // Same points, binned the plain way (a face exactly on a voxel boundary may bin a few
      // float-rounded points one voxel over, so the counts compared are points, not voxels).
      uint64_t hits = 0;
      for (const perception::BlockDelta& b : delta->blocks) {
        for (const perception::VoxelSample& v : b.voxels) hits += v.hits;
      }
      if (hits != cloud.points.size() || binned.points.empty()) {
        return absl::InternalError("the baseline and the integrator saw different points");
      }
    }
    voxels += static_cast<double>(delta->voxel_count());
    blocks += static_cast<double>(delta->blocks.size());
    t0 = Clock::now();
    absl::StatusOr<engine::IntegrateStats> stored =
        engine->spatial().IntegrateVoxels(kSpatialAgent, "", *delta);
    store_ms.push_back(Ms(Clock::now() - t0));
    if (!stored.ok()) return stored.status();
    result.walked_m += step;
    if (f % 20 == 0 || f + 1 == frames) Progress(Bar("walking", f + 1, frames));
  }
  std::cerr << '\n';
  result.frames = frames;
  result.integrate_mean_ms = Mean(integrate_ms);
  result.integrate_p50_ms = Percentile(integrate_ms, 0.5);
  result.integrate_p99_ms = Percentile(integrate_ms, 0.99);
  result.baseline_mean_ms = Mean(baseline_ms);
  result.store_mean_ms = Mean(store_ms);
  result.store_p50_ms = Percentile(store_ms, 0.5);
  result.store_p99_ms = Percentile(store_ms, 0.99);
  result.voxels_per_frame = frames ? voxels / static_cast<double>(frames) : 0;
  result.blocks_per_frame = frames ? blocks / static_cast<double>(frames) : 0;

  ASSIGN_OR_RETURN(std::vector<engine::PlaceInfo> places, engine->spatial().Places(kSpatialAgent));
  if (!places.empty()) {
    result.voxels = places[0].voxels;
    result.blocks = places[0].blocks;
    result.free_cells = places[0].occupancy.free_cells;
    result.obstacle_cells = places[0].occupancy.obstacle_cells;
  }
  ASSIGN_OR_RETURN(uint64_t bytes, engine->spatial().StoredBytes(kSpatialAgent));
  result.logical_bytes = bytes;

  // Across the town, corner to corner, on what the walk mapped (a short walk: to its end).
  engine::PathQuery query;
  query.start = {1.0, 1.0};
  query.goal = {599.0, 599.0, 599.0, 599.0};
  if (result.walked_m < kTourLengthM) {
    const Eigen::Vector2d end = walker.Advance(0.0).first;
    query.goal = {end.x(), end.y(), end.x(), end.y()};
  }
  absl::StatusOr<engine::PathResult> path;
  for (const double weight : {1.0, kWeightedAStar}) {
    query.heuristic_weight = weight;
    const Clock::time_point t0 = Clock::now();
    path = engine->spatial().PlanPath(kSpatialAgent, query);
    const double ms = Ms(Clock::now() - t0);
    if (!path.ok()) return path.status();
    PlanFigures& figures = weight == 1.0 ? result.exact_plan : result.weighted_plan;
    figures = {path->found, ms, path->length_m, path->cost, path->expanded};
  }
  result.plan_goal_x = query.goal.min_x;
  result.plan_goal_y = query.goal.min_y;

  if (!config.out_dir.empty()) {
    fs::create_directories(config.out_dir);
    ASSIGN_OR_RETURN(engine::OccupancyWindow window,
                     engine->spatial().Occupancy(kSpatialAgent, "", std::nullopt, 2048));
    std::vector<engine::Building> buildings;
    ASSIGN_OR_RETURN(std::string png,
                     engine->spatial().RenderOccupancy(window, path->waypoints, buildings));
    std::ofstream(config.out_dir + "/map.png", std::ios::binary) << png;
  }

  RETURN_IF_ERROR(engine->Flush());
  result.flushed_bytes = DirectoryBytes(engine_config.data_dir);
  RETURN_IF_ERROR(engine->Compact());
  result.disk_bytes = DirectoryBytes(engine_config.data_dir);
  engine.reset();
  const Clock::time_point reopen = Clock::now();
  opened = engine::Engine::Open(engine_config);
  if (!opened.ok()) return opened.status();
  result.reload_s = Ms(Clock::now() - reopen) / 1000.0;
  opened->reset();
  fs::remove_all(root);
  return result;
}

absl::Status WriteSpatialReport(const SpatialBenchConfig& config, const SpatialBenchResult& r) {
  std::filesystem::create_directories(config.out_dir);
  std::ofstream md(config.out_dir + "/spatial.md");
  const auto found = [](const PlanFigures& p) { return p.found ? "found" : "not found"; };
  constexpr double kPaperBytes = 161e6;  // ~161 MB saved per agent after 9 h (paper)
  const double scale = config.hours > 0 ? 9.0 / config.hours : 0;
  md << absl::StrFormat(
      "| measure | value |\n|---|---|\n"
      "| frames (%ux%u, %.1f FPS, %.1f h) | %u |\n"
      "| walked | %.1f km |\n"
      "| perception: frame to voxel delta, mean / p50 / p99 | %.2f / %.2f / %.2f ms |\n"
      "| baseline (BackProject + unordered_map binning), mean | %.2f ms (%.2fx slower) |\n"
      "| engine: store delta + update occupancy, mean / p50 / p99 | %.2f / %.2f / %.2f ms |\n"
      "| per frame: voxels / blocks | %.0f / %.0f |\n"
      "| stored voxels / blocks | %u / %u |\n"
      "| occupancy: free / obstacle cells | %u / %u |\n"
      "| spatial records (keys + values) | %.1f MB |\n"
      "| data directory after flush / after compaction | %.1f / %.1f MB |\n"
      "| paper, per agent after 9 h | 161 MB (ours scaled to 9 h: %.1f MB, %.2fx) |\n"
      "| A* (1,1) -> (%.0f,%.0f), exact | %s, %.0f m, cost %.0f, %u cells expanded, %.0f ms |\n"
      "| weighted A* (w = %.0f), same query | %s, %.0f m, cost %.0f (%.3fx), %u cells, %.0f ms "
      "(%.1fx faster) |\n"
      "| reopening: rebuild grids and occupancy from RocksDB | %.2f s |\n",
      config.side, config.side, config.frames_per_s, config.hours, r.frames, r.walked_m / 1000,
      r.integrate_mean_ms, r.integrate_p50_ms, r.integrate_p99_ms, r.baseline_mean_ms,
      r.integrate_mean_ms > 0 ? r.baseline_mean_ms / r.integrate_mean_ms : 0, r.store_mean_ms,
      r.store_p50_ms, r.store_p99_ms, r.voxels_per_frame, r.blocks_per_frame, r.voxels, r.blocks,
      r.free_cells, r.obstacle_cells, r.logical_bytes / 1e6, r.flushed_bytes / 1e6,
      r.disk_bytes / 1e6, r.disk_bytes * scale / 1e6, r.disk_bytes * scale / kPaperBytes,
      r.plan_goal_x, r.plan_goal_y, found(r.exact_plan), r.exact_plan.length_m, r.exact_plan.cost,
      r.exact_plan.expanded, r.exact_plan.ms, kWeightedAStar, found(r.weighted_plan),
      r.weighted_plan.length_m, r.weighted_plan.cost,
      r.exact_plan.cost > 0 ? r.weighted_plan.cost / r.exact_plan.cost : 0,
      r.weighted_plan.expanded, r.weighted_plan.ms,
      r.weighted_plan.ms > 0 ? r.exact_plan.ms / r.weighted_plan.ms : 0, r.reload_s);
  if (!md.good()) return absl::UnavailableError("cannot write spatial.md");
  return absl::OkStatus();
}

}  // namespace ella::tools::bench
