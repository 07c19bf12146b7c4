// The AVX-512 path of candidate_kernels.h: eight candidates per step, the portable path's
// operations in its order (IEEE add, multiply, divide and square root round the same in every
// lane; no fused multiply-adds), so the same bits. No value here is NaN, so min and max agree
// with std::min and std::max too.
#include <cmath>
#include <cstddef>

#include "episodic/candidate_kernels.h"
#include "index/intrinsics.h"

#define ELLA_AVX512 __attribute__((target("avx512f")))

namespace ella::engine::candidate_kernels {
namespace {

/// Running lane-wise minimum and maximum (no value is NaN).
struct LaneExtremes {
  __m512d low, high;
  ELLA_AVX512 LaneExtremes() : low(_mm512_set1_pd(INFINITY)), high(_mm512_set1_pd(-INFINITY)) {}
  ELLA_AVX512 void Add(__m512d v) {
    low = _mm512_min_pd(v, low);
    high = _mm512_max_pd(v, high);
  }
  ELLA_AVX512 criteria::Extremes Reduce() const {
    criteria::Extremes range;
    range.min = _mm512_reduce_min_pd(low);
    range.max = _mm512_reduce_max_pd(high);
    return range;
  }
};

/// The tails shorter than a vector. Before calling them, and so before returning, each function
/// clears the vector registers' upper halves itself: GCC 12 left that out of some of these
/// functions, and the SSE code that ran next (the caller's, or any later) slowed down 2x.
const Kernels& Portable() { return KernelsFor(kernels::KernelPath::kPortable); }

ELLA_AVX512 criteria::Extremes ProximityAvx512(const LocationColumns& columns, const uint32_t* slot,
                                               uint32_t n, const Vec3& at, double epsilon_m,
                                               double* out) {
  const __m512d ax = _mm512_set1_pd(at.x), ay = _mm512_set1_pd(at.y), az = _mm512_set1_pd(at.z);
  const __m512d epsilon = _mm512_set1_pd(epsilon_m), one = _mm512_set1_pd(1.0);
  LaneExtremes range;
  uint32_t j = 0;
  const __m512i location_bit = _mm512_set1_epi64(columns.has_location);
  for (; j + 8 <= n; j += 8) {
    const uint32_t first = slot[j];
    __m512d x, y, z;
    __mmask8 located = 0;
    if (slot[j + 7] - first == 7) {  // slots increase: eight in a row, as without a filter
      x = _mm512_loadu_pd(columns.x + first);
      y = _mm512_loadu_pd(columns.y + first);
      z = _mm512_loadu_pd(columns.z + first);
      const __m512i flags = _mm512_cvtepu8_epi64(
          _mm_loadl_epi64(reinterpret_cast<const __m128i*>(columns.flags + first)));
      located = _mm512_test_epi64_mask(flags, location_bit);
    } else {
      const __m256i s = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slot + j));
      x = _mm512_i32gather_pd(s, columns.x, 8);
      y = _mm512_i32gather_pd(s, columns.y, 8);
      z = _mm512_i32gather_pd(s, columns.z, 8);
      // Flags are bytes: a 32-bit gather could read past the column's end.
      for (uint32_t k = 0; k < 8; ++k) {
        located |= static_cast<__mmask8>((columns.flags[slot[j + k]] & columns.has_location) != 0)
                   << k;
      }
    }
    const __m512d dx = _mm512_sub_pd(x, ax);
    const __m512d dy = _mm512_sub_pd(y, ay);
    const __m512d dz = _mm512_sub_pd(z, az);
    const __m512d squared = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __m512d prox =
        _mm512_maskz_div_pd(located, one, _mm512_add_pd(_mm512_sqrt_pd(squared), epsilon));
    _mm512_storeu_pd(out + j, prox);
    range.Add(prox);
  }
  criteria::Extremes extremes = range.Reduce();
  _mm256_zeroupper();
  extremes.Merge(Portable().proximity(columns, slot + j, n - j, at, epsilon_m, out + j));
  return extremes;
}

static_assert(sizeof(CodeParams) == 32 && offsetof(CodeParams, step) == 0 &&
                  offsetof(CodeParams, codes_norm) == 4 && offsetof(CodeParams, error) == 8 &&
                  offsetof(CodeParams, norm) == 16 && offsetof(CodeParams, inverse_norm) == 24,
              "AddLevel1Avx512 gathers CodeParams' fields at these offsets");

/// Doubles offset, offset + 4, offset + 8 and offset + 12 of each register pair, in order.
ELLA_AVX512 inline __m512d EveryFourthDouble(__m512d z0, __m512d z1, __m512d z2, __m512d z3,
                                             int offset) {
  const __m512i pick = _mm512_setr_epi64(offset, offset + 4, offset + 8, offset + 12, 0, 0, 0, 0);
  const __m512d low = _mm512_permutex2var_pd(z0, pick, z1);
  const __m512d high = _mm512_permutex2var_pd(z2, pick, z3);
  return _mm512_shuffle_f64x2(low, high, 0x44);  // lanes 0-3 of each
}

/// Floats offset, offset + 8, offset + 16 and offset + 24 of each register pair, as doubles.
ELLA_AVX512 inline __m512d EveryEighthFloat(__m512d z0, __m512d z1, __m512d z2, __m512d z3,
                                            int offset) {
  const __m512i pick = _mm512_setr_epi32(offset, offset + 8, offset + 16, offset + 24, 0, 0, 0, 0,
                                         0, 0, 0, 0, 0, 0, 0, 0);
  const __m512 low = _mm512_permutex2var_ps(_mm512_castpd_ps(z0), pick, _mm512_castpd_ps(z1));
  const __m512 high = _mm512_permutex2var_ps(_mm512_castpd_ps(z2), pick, _mm512_castpd_ps(z3));
  return _mm512_cvtps_pd(
      _mm256_insertf128_ps(_mm512_castps512_ps256(low), _mm512_castps512_ps128(high), 1));
}

/// The fields of eight consecutive CodeParams (256 bytes, four registers of two each), one
/// register per field: shuffles instead of five gathers.
ELLA_AVX512 inline void Transposed(const CodeParams* p, __m512d& step, __m512d& codes_norm,
                                   __m512d& error, __m512d& norm, __m512d& inverse_norm) {
  const double* d = reinterpret_cast<const double*>(p);
  const __m512d z0 = _mm512_loadu_pd(d), z1 = _mm512_loadu_pd(d + 8);
  const __m512d z2 = _mm512_loadu_pd(d + 16), z3 = _mm512_loadu_pd(d + 24);
  // Params i's norm is double 4i + 2 and its inverse 4i + 3; its step, codes_norm and error
  // are floats 8i, 8i + 1 and 8i + 2.
  norm = EveryFourthDouble(z0, z1, z2, z3, 2);
  inverse_norm = EveryFourthDouble(z0, z1, z2, z3, 3);
  step = EveryEighthFloat(z0, z1, z2, z3, 0);
  codes_norm = EveryEighthFloat(z0, z1, z2, z3, 1);
  error = EveryEighthFloat(z0, z1, z2, z3, 2);
}

/// exp(x) for x in [-746, 0] within a relative 1e-14, plus half the smallest subnormal where
/// the result is subnormal: x = k ln 2 + r with |r| <= ln 2 / 2 (ln 2 in two parts, so k ln2_hi
/// is exact), e^r by its Taylor series to degree 13 (remainder below 2e-17), times 2^k.
ELLA_AVX512 inline __m512d ExpNear(__m512d x) {
  const __m512d k = _mm512_roundscale_pd(_mm512_mul_pd(x, _mm512_set1_pd(1.4426950408889634)),
                                         _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512d r =
      _mm512_fnmadd_pd(k, _mm512_set1_pd(1.90821492927058770002e-10),
                       _mm512_fnmadd_pd(k, _mm512_set1_pd(6.93147180369123816490e-01), x));
  __m512d p = _mm512_set1_pd(1.0 / 6227020800.0);  // 1/13!
  constexpr double kInverseFactorials[] = {1.0 / 479001600.0,
                                           1.0 / 39916800.0,
                                           1.0 / 3628800.0,
                                           1.0 / 362880.0,
                                           1.0 / 40320.0,
                                           1.0 / 5040.0,
                                           1.0 / 720.0,
                                           1.0 / 120.0,
                                           1.0 / 24.0,
                                           1.0 / 6.0,
                                           0.5,
                                           1.0,
                                           1.0};
  for (const double c : kInverseFactorials) p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(c));
  return _mm512_scalef_pd(p, k);
}

/// Relative widening of the polynomial's value: 100x its error bound.
constexpr double kExpSlack = 1e-12;
/// Absolute widening for subnormal results: this exp and glibc's round them to within half and
/// one of the smallest subnormal, and the widening multiplications round by half of it each.
constexpr double kSubnormalSlack = 4 * 4.9406564584124654e-324;

__attribute__((target("avx512f,avx512dq"))) void RecencyAvx512(const TimeMicros* accessed,
                                                               const uint32_t* slot, uint32_t n,
                                                               TimeMicros query_time,
                                                               double decay_per_hour, double* lo,
                                                               double* hi) {
  const __m512i now = _mm512_set1_epi64(query_time);
  const __m512d zero = _mm512_setzero_pd(), per_hour = _mm512_set1_pd(kMicrosPerHour);
  const __m512d minus_decay = _mm512_set1_pd(-decay_per_hour);
  const __m512d down = _mm512_set1_pd(1 - kExpSlack), up = _mm512_set1_pd(1 + kExpSlack);
  const __m512d slack = _mm512_set1_pd(kSubnormalSlack);
  uint32_t j = 0;
  for (; j + 8 <= n; j += 8) {
    const uint32_t first = slot[j];
    const __m512i at =
        slot[j + 7] - first == 7
            ? _mm512_loadu_si512(accessed + first)
            : _mm512_i32gather_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(slot + j)),
                                     accessed, 8);
    // The exponent exactly as criteria::Recency computes it.
    const __m512d age = _mm512_max_pd(_mm512_cvtepi64_pd(_mm512_sub_epi64(now, at)), zero);
    const __m512d exponent = _mm512_mul_pd(minus_decay, _mm512_div_pd(age, per_hour));
    // Below -746, criteria::Recency is exactly 0.
    const __mmask8 positive = _mm512_cmp_pd_mask(exponent, _mm512_set1_pd(-746.0), _CMP_GE_OQ);
    const __m512d value = ExpNear(_mm512_max_pd(exponent, _mm512_set1_pd(-746.0)));
    _mm512_storeu_pd(lo + j, _mm512_maskz_max_pd(
                                 positive, _mm512_sub_pd(_mm512_mul_pd(value, down), slack), zero));
    _mm512_storeu_pd(hi + j, _mm512_maskz_add_pd(positive, _mm512_mul_pd(value, up), slack));
  }
  _mm256_zeroupper();
  Portable().recency(accessed, slot + j, n - j, query_time, decay_per_hour, lo + j, hi + j);
}

ELLA_AVX512 void AddLevel1Avx512(const CodeQuery& query, const CodeParams* params,
                                 const uint32_t* rows, const int32_t* dots, const uint32_t* owners,
                                 uint32_t count, double* lo, double* hi) {
  const char* base = reinterpret_cast<const char*>(params);
  const __m512d quant_step = _mm512_set1_pd(query.quant_step);
  const __m512d quant_error = _mm512_set1_pd(query.quant_error);
  const __m512d query_norm = _mm512_set1_pd(query.norm);
  const __m512d unit_error = _mm512_set1_pd(query.unit_error);
  const __m512d growth = _mm512_set1_pd(1 + 1e-9);
  const __m512d slack = _mm512_set1_pd(kCosineSlack);
  const __m512d zero = _mm512_setzero_pd();
  uint32_t r = 0;
  for (; r + 8 <= count; r += 8) {
    __m512d step, codes_norm, error, norm, inverse_norm;
    // Rows need not increase: all eight are compared with first, first + 1, ...
    const __m256i row_block = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows + r));
    const __m256i in_a_row = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(rows[r])),
                                              _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    if (_mm256_movemask_epi8(_mm256_cmpeq_epi32(row_block, in_a_row)) == -1) {
      Transposed(params + rows[r], step, codes_norm, error, norm, inverse_norm);
    } else {
      const __m512i at = _mm512_slli_epi64(_mm512_cvtepu32_epi64(row_block), 5);
      step = _mm512_cvtps_pd(_mm512_i64gather_ps(at, base + 0, 1));
      codes_norm = _mm512_cvtps_pd(_mm512_i64gather_ps(at, base + 4, 1));
      error = _mm512_cvtps_pd(_mm512_i64gather_ps(at, base + 8, 1));
      norm = _mm512_i64gather_pd(at, base + 16, 1);
      inverse_norm = _mm512_i64gather_pd(at, base + 24, 1);
    }
    const __m512d dot =
        _mm512_cvtepi32_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(dots + r)));
    // Level1Bounds, operation by operation.
    const __m512d center =
        _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(step, quant_step), dot), inverse_norm);
    const __m512d spread = _mm512_add_pd(
        _mm512_add_pd(
            _mm512_mul_pd(
                _mm512_mul_pd(
                    _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(step, quant_error), codes_norm),
                                  _mm512_mul_pd(query_norm, error)),
                    inverse_norm),
                growth),
            unit_error),
        slack);
    const __mmask8 nonzero = query.zero ? 0 : _mm512_cmp_pd_mask(norm, zero, _CMP_NEQ_OQ);
    const __m512d b_lo = _mm512_maskz_sub_pd(nonzero, center, spread);
    const __m512d b_hi = _mm512_maskz_add_pd(nonzero, center, spread);
    const uint32_t first = owners[r];
    if (owners[r + 7] - first == 7) {  // distinct and increasing: eight in a row
      _mm512_storeu_pd(lo + first, _mm512_add_pd(_mm512_loadu_pd(lo + first), b_lo));
      _mm512_storeu_pd(hi + first, _mm512_add_pd(_mm512_loadu_pd(hi + first), b_hi));
    } else {
      alignas(64) double lows[8], highs[8];
      _mm512_store_pd(lows, b_lo);
      _mm512_store_pd(highs, b_hi);
      for (uint32_t k = 0; k < 8; ++k) {
        lo[owners[r + k]] += lows[k];
        hi[owners[r + k]] += highs[k];
      }
    }
  }
  _mm256_zeroupper();
  Portable().add_level1(query, params, rows + r, dots + r, owners + r, count - r, lo, hi);
}

/// constant + offset + v * scale, as Normalized in the portable path.
struct VectorTerm {
  __m512d weight, shift, scale;
  ELLA_AVX512 explicit VectorTerm(const ScoreBoundTerms::Term& t)
      : weight(_mm512_set1_pd(t.weight)),
        shift(_mm512_set1_pd(t.constant + t.offset)),
        scale(_mm512_set1_pd(t.scale)) {}
  ELLA_AVX512 __m512d Weighted(__m512d v) const {
    return _mm512_mul_pd(weight, _mm512_add_pd(shift, _mm512_mul_pd(v, scale)));
  }
  /// weight * std::clamp(normalised v, 0, 1).
  ELLA_AVX512 __m512d WeightedClamped(__m512d v) const {
    const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
    __m512d x = _mm512_add_pd(shift, _mm512_mul_pd(v, scale));
    x = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(one, x, _CMP_LT_OQ), x, one);
    x = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(x, zero, _CMP_LT_OQ), x, zero);
    return _mm512_mul_pd(weight, x);
  }
};

ELLA_AVX512 void ScoreBoundsAvx512(const ScoreBoundTerms& terms, const double* recency_lo,
                                   const double* recency_hi, const double* proximity,
                                   const double* lo, const double* hi, uint32_t n, double* score_lo,
                                   double* score_hi) {
  const VectorTerm rec(terms.recency), prox(terms.proximity), rel(terms.relevance);
  const __m512d weight_sum = _mm512_set1_pd(terms.weight_sum);
  const __m512d slack = _mm512_set1_pd(terms.slack);
  uint32_t j = 0;
  for (; j + 8 <= n; j += 8) {
    __m512d low = rec.Weighted(_mm512_loadu_pd(recency_lo + j));
    __m512d high = rec.Weighted(_mm512_loadu_pd(recency_hi + j));
    if (terms.proximity_used) {
      const __m512d near = prox.Weighted(_mm512_loadu_pd(proximity + j));
      low = _mm512_add_pd(low, near);
      high = _mm512_add_pd(high, near);
    }
    if (terms.relevance_used) {
      low = _mm512_add_pd(low, rel.WeightedClamped(_mm512_loadu_pd(lo + j)));
      high = _mm512_add_pd(high, rel.WeightedClamped(_mm512_loadu_pd(hi + j)));
    }
    _mm512_storeu_pd(score_lo + j, _mm512_sub_pd(_mm512_div_pd(low, weight_sum), slack));
    _mm512_storeu_pd(score_hi + j, _mm512_add_pd(_mm512_div_pd(high, weight_sum), slack));
  }
  _mm256_zeroupper();
  Portable().score_bounds(terms, recency_lo + j, recency_hi + j, proximity + j, lo + j, hi + j,
                          n - j, score_lo + j, score_hi + j);
}

ELLA_AVX512 uint32_t SelectAvx512(const double* values, uint32_t n, double bound, bool at_least,
                                  uint32_t* out) {
  const __m512d b = _mm512_set1_pd(bound);
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  uint32_t found = 0, j = 0;
  for (; j + 16 <= n; j += 16) {
    const __m512d v0 = _mm512_loadu_pd(values + j), v1 = _mm512_loadu_pd(values + j + 8);
    const __mmask8 m0 =
        at_least ? _mm512_cmp_pd_mask(v0, b, _CMP_GE_OQ) : _mm512_cmp_pd_mask(v0, b, _CMP_LE_OQ);
    const __mmask8 m1 =
        at_least ? _mm512_cmp_pd_mask(v1, b, _CMP_GE_OQ) : _mm512_cmp_pd_mask(v1, b, _CMP_LE_OQ);
    const __mmask16 m = static_cast<__mmask16>(m0 | (m1 << 8));
    // Most blocks hold none: compressing an empty mask still costs its full latency.
    if (m == 0) continue;
    _mm512_mask_compressstoreu_epi32(
        out + found, m, _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(j)), lanes));
    found += static_cast<uint32_t>(__builtin_popcount(m));
  }
  for (; j < n; ++j) {
    out[found] = j;
    found += at_least ? values[j] >= bound : values[j] <= bound;
  }
  return found;
}

ELLA_AVX512 criteria::Extremes ExtremesAvx512(const double* values, uint32_t n) {
  LaneExtremes range;
  uint32_t j = 0;
  for (; j + 8 <= n; j += 8) range.Add(_mm512_loadu_pd(values + j));
  criteria::Extremes extremes = range.Reduce();
  _mm256_zeroupper();
  extremes.Merge(Portable().extremes(values + j, n - j));
  return extremes;
}

ELLA_AVX512 uint32_t FindAboveAvx512(const double* values, uint32_t begin, uint32_t n,
                                     double bound) {
  const __m512d b = _mm512_set1_pd(bound);
  uint32_t j = begin;
  for (; j + 8 <= n; j += 8) {
    const __mmask8 m = _mm512_cmp_pd_mask(_mm512_loadu_pd(values + j), b, _CMP_GT_OQ);
    if (m != 0) return j + static_cast<uint32_t>(__builtin_ctz(m));
  }
  for (; j < n; ++j) {
    if (values[j] > bound) return j;
  }
  return n;
}

}  // namespace

const Kernels& Avx512Kernels() {
  static constexpr Kernels kAvx512{&ProximityAvx512,   &RecencyAvx512, &AddLevel1Avx512,
                                   &ScoreBoundsAvx512, &SelectAvx512,  &ExtremesAvx512,
                                   &FindAboveAvx512};
  return kAvx512;
}

}  // namespace ella::engine::candidate_kernels
