#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ella::tools::bench {

/// The load mode: many simulated agents sharing one server, each adding one event and retrieving
/// once per simulated second (one simulated second per wall-clock second).
struct LoadConfig {
  size_t agents = 1000;        ///< simulated agents, each its own memory
  double duration_s = 600;     ///< how long the load runs
  size_t client_threads = 16;  ///< threads issuing the calls (each owns a share of the agents)
  uint32_t top_k = 10;
  uint32_t seed = 1;
  std::string work_dir;       ///< data directory parent; a temp dir when empty
  size_t search_threads = 0;  ///< the server's threads per retrieval; 0 = one per core
  /// A running server or proxy (HOST:PORT) to load instead of an in-process server: its
  /// agents load-agent-N are created there, or reused when they exist. RSS is then only this
  /// process's (the clients').
  std::string target;
  std::string token;  ///< bearer token for `target` (an admin's: the run creates agents)
};

/// One wall-clock second of the load.
struct LoadSecond {
  size_t second = 0;
  size_t calls = 0, errors = 0;
  size_t late = 0;  ///< calls started more than a second after they were due
  double add_p50_ms = 0, add_p99_ms = 0, retrieve_p50_ms = 0, retrieve_p99_ms = 0;
  double rss_mb = 0;  ///< of the whole process: the in-process server and its clients
};

struct LoadResult {
  std::vector<LoadSecond> seconds;
  size_t calls = 0, errors = 0, late = 0;
  double add_p50_ms = 0, add_p99_ms = 0, retrieve_p50_ms = 0, retrieve_p99_ms = 0;
  double max_rss_mb = 0;
};

/// Runs the load against a real in-process server over loopback gRPC, or against
/// `config.target`. Progress goes to stderr.
absl::StatusOr<LoadResult> RunLoad(const LoadConfig& config);

/// load.csv (per second), load.md (summary) and load.png (p99 and RSS over time).
absl::Status WriteLoadReports(const LoadConfig& config, const LoadResult& result,
                              const std::string& out_dir);

}  // namespace ella::tools::bench
