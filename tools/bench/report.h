#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "bench_runner.h"

namespace ella::tools::bench {

/// results.csv: one row per (N, method), every figure.
absl::Status WriteCsv(const std::vector<BenchRow>& rows, const std::string& path);
/// results.md: the same as a Markdown table.
absl::Status WriteMarkdown(const std::vector<BenchRow>& rows, const std::string& header,
                           const std::string& path);
/// latency.png: p50 latency against N, log-log, one line per method.
absl::Status WritePlot(const std::vector<BenchRow>& rows, const std::string& path);

}  // namespace ella::tools::bench
