#pragma once

// Small helpers shared by the benchmark's modes.
#include <cstdint>
#include <string>
#include <vector>

namespace ella::tools::bench {

/// Resident set size of this process in bytes (Linux /proc).
uint64_t ResidentBytes();
/// The bytes of the files under `path`; files that a background compaction deletes while the
/// walk runs count as gone.
uint64_t DirectoryBytes(const std::string& path);
/// The value at quantile p (0..1) of `values` (0 when empty).
double Percentile(std::vector<double> values, double p);
/// "label [#####-----] done/total".
std::string Bar(const std::string& label, size_t done, size_t total);
/// Rewrites the progress line on stderr.
void Progress(const std::string& line);

}  // namespace ella::tools::bench
