// In-process runs and benchmarks: step a world with built-in clients, render every agent's view
// on a pool of threads, record trajectories and frames, and time it; and the same with clients
// over loopback gRPC.
#pragma once

#include <atomic>
#include <string>

#include "absl/status/statusor.h"
#include "renderer.h"
#include "scenario.h"
#include "town.h"

namespace ella::sim {

struct RunConfig {
  int64_t steps = 3600;          ///< world steps to run (a scenario ends earlier)
  bool render = true;            ///< render every agent's view each step
  CameraConfig camera;           ///< for rendering
  int threads = 2;               ///< render threads
  uint64_t seed = 1;             ///< for the wandering clients
  std::string trajectories_csv;  ///< "" none; else step,agent,x,y,place every trajectory_every
  int64_t trajectory_every = 10;
  std::string frames_dir;  ///< "" none; else every agent's frame files (frame_files.h)
  int64_t frame_every = 600;
  std::optional<Scenario> scenario;
  std::string report_path;  ///< scenario report ("" none)
  /// When set and true (e.g. by SIGINT), the run ends after the current step.
  const std::atomic<bool>* stop = nullptr;
};

struct RunResult {
  int64_t steps = 0;
  double seconds = 0;  ///< wall time
  double steps_per_second = 0;
  std::string report_json;  ///< the scenario's, if any
  bool stopped = false;     ///< ended by RunConfig::stop before its steps or scenario were done
};

// Runs the town's characters as wandering clients.
absl::StatusOr<RunResult> RunInProcess(const Town& town, const RunConfig& config);

// Runs a server on loopback and one gRPC client thread per character (wanderers); frames are
// requested per `camera` (rgb, depth, segmentation as set there).
absl::StatusOr<RunResult> RunOverGrpc(const Town& town, const RunConfig& config);

}  // namespace ella::sim
