#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bandwidth.h"

namespace ella::tools::bench {

/// What ella-bench measures and how long it may take.
struct BenchConfig {
  std::vector<size_t> sizes = {1000, 10000, 100000};  ///< N: events in the agent's memory
  size_t queries = 200;                ///< measured queries per method and N (after warm-up)
  size_t warmup_queries = 10;          ///< unmeasured queries first (caches, thread-local scratch)
  double max_seconds_per_method = 20;  ///< stops a slow method early at large N
  uint32_t top_k = 10;
  size_t ingest_batch = 100;  ///< events per AddEvents call while loading
  bool paper_dims = false;    ///< 1536-d text + 512-d image vectors made by the client
  uint32_t seed = 1;
  std::string work_dir;       ///< data directory parent; a temp dir when empty
  size_t search_threads = 0;  ///< the server's threads per retrieval; 0 = one per core
  /// The buffer MeasureReadBandwidth sums; far beyond the caches.
  size_t bandwidth_bytes = size_t{1} << 30;
  double stall_seconds = 3.0;  ///< MeasureStalls' duration
  /// Run only the methods whose name contains one of these words (all when empty).
  std::vector<std::string> methods;
  /// FAISS's HNSW graph is built only up to this N: its build at 1M takes far longer than the
  /// rest of the run on two cores.
  size_t faiss_hnsw_max_n = 100000;
  size_t faiss_shortlist = 1000;  ///< events per modality a FAISS index hands to the formula
};

/// One method at one N. Per-N figures (ingest, size, start-up) repeat on every row of that N.
struct BenchRow {
  size_t n = 0;
  std::string method;  ///< e.g. "reference in-process"
  size_t queries = 0;  ///< measured
  double p50_ms = 0, p95_ms = 0, p99_ms = 0;
  double qps_1_thread = 0, qps_2_threads = 0;
  double recall_at_k = 1.0;      ///< of exact mode's top k (exact mode equals the reference)
  double identical_share = 1.0;  ///< queries ranked exactly as exact mode ranks them
  size_t compared_queries = 0;   ///< queries the two figures above are taken over
  double ingest_events_per_s = 0;
  double rss_bytes_per_event = 0;
  double disk_bytes_per_event = 0;
  double startup_ms = 0;
  /// Full scans only (0 otherwise): the vector bytes (codes or float32) plus location and last
  /// access one query reads, that over the p50 latency, and the share of the machine's read
  /// bandwidth with as many threads as the method uses.
  uint64_t bytes_per_query = 0;
  double read_gb_per_s = 0;
  double bandwidth_share = 0;
  double index_build_s = 0;  ///< FAISS methods: building the index over the N events
};

/// The machine the run measured, in the same run.
struct BenchMachine {
  size_t cores = 0;
  double read_gb_per_s_1_thread = 0;  ///< MeasureReadBandwidth (bandwidth.h)
  double read_gb_per_s_all_threads = 0;
  Stalls stalls;              ///< MeasureStalls on every core (bandwidth.h)
  size_t search_threads = 0;  ///< the server's threads per retrieval
  double load_average = 0;    ///< 1-minute, before the run
};

struct BenchResult {
  BenchMachine machine;
  std::vector<BenchRow> rows;
};

/// Loads a synthetic town memory through a real in-process server over loopback gRPC, growing
/// it to each N in turn, and measures every method at every N. Progress goes to stderr.
absl::StatusOr<BenchResult> RunBench(const BenchConfig& config);

}  // namespace ella::tools::bench
