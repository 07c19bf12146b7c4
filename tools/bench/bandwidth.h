#pragma once

// The machine's memory read bandwidth, the floor every full-scan method is measured against.
#include <cstddef>

namespace ella::tools::bench {

/// GB/s (1e9 bytes) of a plain sum over a buffer of `bytes` (far beyond the caches) split over
/// `threads` threads: the best of `passes` passes, after one that faults the pages in.
double MeasureReadBandwidth(size_t threads, size_t bytes = size_t{1} << 30, int passes = 5);

/// How often the machine takes a running thread away: `threads` threads read random words of a
/// buffer of `bytes` for `seconds` and note every gap of over 5 ms between two batches of 64
/// reads. A virtual machine whose host reclaims busy vCPUs shows such gaps; they set the floor
/// of a multi-threaded query's tail latency, whatever the query does.
struct Stalls {
  double per_second = 0;  ///< gaps over 5 ms per second, summed over the threads
  double max_ms = 0;      ///< the longest gap
};
Stalls MeasureStalls(size_t threads, size_t bytes = size_t{1} << 30, double seconds = 3.0);

}  // namespace ella::tools::bench
