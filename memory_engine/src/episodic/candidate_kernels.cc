#include "episodic/candidate_kernels.h"

#include <algorithm>

namespace ella::engine::candidate_kernels {

/// candidate_kernels_avx512.cc.
const Kernels& Avx512Kernels();

namespace {

criteria::Extremes ProximityPortable(const LocationColumns& columns, const uint32_t* slot,
                                     uint32_t n, const Vec3& at, double epsilon_m, double* out) {
  criteria::Extremes range;
  for (uint32_t j = 0; j < n; ++j) {
    const uint32_t s = slot[j];
    const double prox =
        (columns.flags[s] & columns.has_location)
            ? criteria::Proximity(at, Vec3{columns.x[s], columns.y[s], columns.z[s]}, epsilon_m)
            : 0.0;
    out[j] = prox;
    range.Add(prox);
  }
  return range;
}

void RecencyPortable(const TimeMicros* accessed, const uint32_t* slot, uint32_t n,
                     TimeMicros query_time, double decay_per_hour, double* lo, double* hi) {
  for (uint32_t j = 0; j < n; ++j) {
    lo[j] = hi[j] = criteria::Recency(query_time, accessed[slot[j]], decay_per_hour);
  }
}

void AddLevel1Portable(const CodeQuery& query, const CodeParams* params, const uint32_t* rows,
                       const int32_t* dots, const uint32_t* owners, uint32_t count, double* lo,
                       double* hi) {
  for (uint32_t r = 0; r < count; ++r) {
    const Bounds b = Level1Bounds(query, params[rows[r]], dots[r]);
    lo[owners[r]] += b.lo;
    hi[owners[r]] += b.hi;
  }
}

double Normalized(const ScoreBoundTerms::Term& t, double v) {
  return t.constant + t.offset + v * t.scale;
}

void ScoreBoundsPortable(const ScoreBoundTerms& terms, const double* recency_lo,
                         const double* recency_hi, const double* proximity, const double* lo,
                         const double* hi, uint32_t n, double* score_lo, double* score_hi) {
  for (uint32_t j = 0; j < n; ++j) {
    double low = terms.recency.weight * Normalized(terms.recency, recency_lo[j]);
    double high = terms.recency.weight * Normalized(terms.recency, recency_hi[j]);
    if (terms.proximity_used) {
      const double near = terms.proximity.weight * Normalized(terms.proximity, proximity[j]);
      low += near;
      high += near;
    }
    if (terms.relevance_used) {
      low += terms.relevance.weight * std::clamp(Normalized(terms.relevance, lo[j]), 0.0, 1.0);
      high += terms.relevance.weight * std::clamp(Normalized(terms.relevance, hi[j]), 0.0, 1.0);
    }
    score_lo[j] = low / terms.weight_sum - terms.slack;
    score_hi[j] = high / terms.weight_sum + terms.slack;
  }
}

uint32_t SelectPortable(const double* values, uint32_t n, double bound, bool at_least,
                        uint32_t* out) {
  uint32_t found = 0;
  for (uint32_t j = 0; j < n; ++j) {
    out[found] = j;
    found += at_least ? values[j] >= bound : values[j] <= bound;
  }
  return found;
}

criteria::Extremes ExtremesPortable(const double* values, uint32_t n) {
  criteria::Extremes range;
  for (uint32_t j = 0; j < n; ++j) range.Add(values[j]);
  return range;
}

uint32_t FindAbovePortable(const double* values, uint32_t begin, uint32_t n, double bound) {
  for (uint32_t j = begin; j < n; ++j) {
    if (values[j] > bound) return j;
  }
  return n;
}

constexpr Kernels kPortable{&ProximityPortable,   &RecencyPortable, &AddLevel1Portable,
                            &ScoreBoundsPortable, &SelectPortable,  &ExtremesPortable,
                            &FindAbovePortable};

}  // namespace

const Kernels& KernelsFor(kernels::KernelPath path) {
  // Every CPU with AVX-512 VNNI so far has AVX-512 DQ (64-bit integer conversions) as well; the
  // check keeps one without it on the portable path.
  static const bool dq = __builtin_cpu_supports("avx512dq");
  return path == kernels::KernelPath::kAvx512Vnni && dq ? Avx512Kernels() : kPortable;
}

const Kernels& Active() {
  static const Kernels& active = KernelsFor(kernels::ActivePath());
  return active;
}

}  // namespace ella::engine::candidate_kernels
