#pragma once

// ella-bench --knowledge: semantic memory query latency as one agent's knowledge grows.
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ella::tools::bench {

struct KnowledgeBenchConfig {
  std::vector<uint64_t> sizes = {10000, 100000};  ///< knowledge items in memory, grown in one agent
  size_t queries = 200;                           ///< measured queries per method and size
  uint32_t top_k = 10;
  uint32_t seed = 1;
  double max_seconds_per_method = 20;  ///< stop measuring one method at one size after this long
  std::string work_dir;                ///< data directory parent; a temp dir when empty
};

struct KnowledgeRow {
  uint64_t items = 0;
  uint64_t nodes = 0;
  std::string method;
  size_t queries = 0;
  double p50_ms = 0, p99_ms = 0, mean_ms = 0;
  /// For exact QueryKnowledge: the share of queries ranked exactly as the reference; else -1.
  double identical = -1;
  double ingest_items_per_s = 0;  ///< of the growth step before this size
};

/// Grows a synthetic community's knowledge and times QueryKnowledge (exact, reference) and
/// MultiHop in-process and over loopback gRPC. Progress goes to stderr.
absl::StatusOr<std::vector<KnowledgeRow>> RunKnowledgeBench(const KnowledgeBenchConfig& config);

/// knowledge.csv and knowledge.md.
absl::Status WriteKnowledgeReports(const std::vector<KnowledgeRow>& rows,
                                   const std::string& out_dir);

}  // namespace ella::tools::bench
