#pragma once

// The machine's memory read bandwidth, the floor every full-scan method is measured against.
#include <cstddef>

namespace ella::tools::bench {

/// GB/s (1e9 bytes) of a plain sum over a buffer of `bytes` (far beyond the caches) split over
/// `threads` threads: the best of `passes` passes, after one that faults the pages in.
double MeasureReadBandwidth(size_t threads, size_t bytes = size_t{1} << 30, int passes = 5);

}  // namespace ella::tools::bench
