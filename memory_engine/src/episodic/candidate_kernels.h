#pragma once

// The per-candidate passes of the exact search (exact_search.cc) as batch kernels: a portable
// path and, chosen with the int8 kernels' path (kernels::ActivePath), an AVX-512 one. Each pass
// but `recency` does the arithmetic of its scalar original in the same order, so every path
// gives the same bits. `recency` gives brackets: exact on the portable path, a polynomial exp
// widened by its error bound on AVX-512 (glibc's exp does not vectorise); the search computes the
// exact value only where a bracket decides something (extremes, finalists).
#include <cstdint>

#include "episodic/criteria.h"
#include "index/code_kernels.h"
#include "index/vector_code.h"

namespace ella::engine::candidate_kernels {

/// One chunk's location columns (EventIndex::Chunk).
struct LocationColumns {
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  const uint8_t* flags = nullptr;
  uint8_t has_location = 0;  ///< the flag bit set when the event has a location
};

/// The normalisations and weights of a query's score bounds (exact_search.cc's ScoreBounds):
/// a normalised criterion is constant + offset + v * scale.
struct ScoreBoundTerms {
  struct Term {
    double weight = 0.0;
    double constant = 0.0, offset = 0.0, scale = 0.0;
  };
  Term recency, proximity, relevance;
  bool proximity_used = false;
  bool relevance_used = false;
  double weight_sum = 1.0;
  double slack = 0.0;  ///< taken off the lower and added to the upper bound
};

struct Kernels {
  /// out[j] = criteria::Proximity(at, event slot[j]) (0 without a location) for j < n; returns
  /// their extremes.
  criteria::Extremes (*proximity)(const LocationColumns& columns, const uint32_t* slot, uint32_t n,
                                  const Vec3& at, double epsilon_m, double* out);
  /// lo[j] <= criteria::Recency(query_time, accessed[slot[j]], decay_per_hour) <= hi[j] for
  /// j < n (decay_per_hour > 0).
  void (*recency)(const TimeMicros* accessed, const uint32_t* slot, uint32_t n,
                  TimeMicros query_time, double decay_per_hour, double* lo, double* hi);
  /// For r < count: lo[owner[r]] += Level1Bounds(query, params[rows[r]], dots[r]).lo, and
  /// likewise hi. Owners are distinct.
  void (*add_level1)(const CodeQuery& query, const CodeParams* params, const uint32_t* rows,
                     const int32_t* dots, const uint32_t* owners, uint32_t count, double* lo,
                     double* hi);
  /// Score bounds from recency brackets, exact proximity and relevance brackets [lo, hi].
  void (*score_bounds)(const ScoreBoundTerms& terms, const double* recency_lo,
                       const double* recency_hi, const double* proximity, const double* lo,
                       const double* hi, uint32_t n, double* score_lo, double* score_hi);
  /// The j < n with values[j] >= bound (at_least) or <= bound (otherwise), increasing, into
  /// out (room for n); returns how many.
  uint32_t (*select)(const double* values, uint32_t n, double bound, bool at_least, uint32_t* out);
  /// The extremes of values[0, n).
  criteria::Extremes (*extremes)(const double* values, uint32_t n);
  /// The first j in [begin, n) with values[j] > bound, or n.
  uint32_t (*find_above)(const double* values, uint32_t begin, uint32_t n, double bound);
};

/// The kernels of one path: AVX-512 where the int8 path is the AVX-512 one, else portable.
const Kernels& KernelsFor(kernels::KernelPath path);
/// The kernels of kernels::ActivePath().
const Kernels& Active();

}  // namespace ella::engine::candidate_kernels
