// The VNNI paths of Int8DotBatch (code_kernels.h). vpdpbusd multiplies unsigned bytes by
// signed bytes and adds groups of four into 32-bit lanes in one instruction, where AVX2 needs
// abs, sign, maddubs, madd and add. The codes are made unsigned by flipping their sign bit
// (c + 128), so each row's sum is codes . query + 128 * sum(query); that bias is subtracted,
// and the result is the same exact integer as on every other path (no lane can overflow:
// 255 * 127 * 4 per group, at most a few thousand groups).
#include "index/code_kernels.h"
#include "index/intrinsics.h"

namespace ella::engine::kernels {
namespace {

int32_t QueryBias(const int8_t* query, uint32_t padded_dim) {
  int32_t sum = 0;
  for (uint32_t i = 0; i < padded_dim; ++i) sum += query[i];
  return 128 * sum;
}

__attribute__((target("avx2,avxvnni"))) inline __m256i VnniStep256(__m256i acc, const int8_t* codes,
                                                                   __m256i q) {
  const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(codes));
  return _mm256_dpbusd_avx_epi32(acc, _mm256_xor_si256(c, _mm256_set1_epi8(-128)), q);
}

__attribute__((target("avx2"))) inline int32_t Lanes256(__m256i acc) {
  const __m128i sum4 = _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
  const __m128i sum2 = _mm_add_epi32(sum4, _mm_unpackhi_epi64(sum4, sum4));
  return _mm_cvtsi128_si32(_mm_add_epi32(sum2, _mm_shuffle_epi32(sum2, 1)));
}

/// 64 code bytes.
__attribute__((target("avx512f,avx512bw,avx512vnni"))) inline __m512i VnniStep512(
    __m512i acc, const int8_t* codes, __m512i q) {
  // An unmasked load: with an all-ones mask, masked loads ran the scan at 2/3 of the speed.
  const __m512i c = _mm512_loadu_si512(codes);
  return _mm512_dpbusd_epi32(acc, _mm512_xor_si512(c, _mm512_set1_epi8(-128)), q);
}

/// The first 32 code bytes of a half-width block under `mask` (the rest read as zero and, times
/// the query's zeros, add nothing).
__attribute__((target("avx512f,avx512bw,avx512vnni"))) inline __m512i VnniTail512(
    __m512i acc, const int8_t* codes, __mmask64 mask, __m512i q) {
  const __m512i c = _mm512_maskz_loadu_epi8(mask, codes);
  return _mm512_dpbusd_epi32(acc, _mm512_xor_si512(c, _mm512_set1_epi8(-128)), q);
}

/// Rows fetched ahead of the four being summed: the hardware prefetcher alone left the scan at
/// 70-80% of the read bandwidth, eight rows ahead reach 85-100% (1 thread, 384 and 1536 dims).
constexpr size_t kPrefetchRows = 8;

__attribute__((target("avx512f"))) inline void PrefetchRow(const int8_t* row, size_t bytes) {
  for (size_t line = 0; line < bytes; line += 64) {
    _mm_prefetch(reinterpret_cast<const char*>(row) + line, _MM_HINT_T0);
  }
}

__attribute__((target("avx512f"))) inline int32_t Lanes512(__m512i acc) {
  return _mm512_reduce_add_epi32(acc);
}

/// The sums of four rows' 16 lanes at once: interleaving pairs of rows and adding halves every
/// lane count, where summing each row through memory took 16 scalar adds per row.
__attribute__((target("avx512f"))) inline __m128i Lanes512x4(__m512i a0, __m512i a1, __m512i a2,
                                                             __m512i a3) {
  // Per 128-bit lane: [a0, a1, a0, a1] and [a2, a3, a2, a3] partial sums...
  const __m512i t01 =
      _mm512_add_epi32(_mm512_unpacklo_epi32(a0, a1), _mm512_unpackhi_epi32(a0, a1));
  const __m512i t23 =
      _mm512_add_epi32(_mm512_unpacklo_epi32(a2, a3), _mm512_unpackhi_epi32(a2, a3));
  // ... then [a0, a1, a2, a3], and the four 128-bit lanes added.
  const __m512i u =
      _mm512_add_epi32(_mm512_unpacklo_epi64(t01, t23), _mm512_unpackhi_epi64(t01, t23));
  const __m256i h = _mm256_add_epi32(_mm512_castsi512_si256(u), _mm512_extracti64x4_epi64(u, 1));
  return _mm_add_epi32(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
}

}  // namespace

__attribute__((target("avx2,avxvnni"))) void Int8DotBatchAvxVnni(const int8_t* codes, size_t stride,
                                                                 const uint32_t* rows, size_t count,
                                                                 const int8_t* query,
                                                                 uint32_t padded_dim,
                                                                 int32_t* out) {
  const uint32_t blocks = padded_dim / kBlockDims;
  const int32_t bias = QueryBias(query, padded_dim);
  size_t r = 0;
  // Four rows at a time share every query load and hide each other's latency.
  for (; r + 4 <= count; r += 4) {
    const int8_t* v0 = codes + rows[r] * stride;
    const int8_t* v1 = codes + rows[r + 1] * stride;
    const int8_t* v2 = codes + rows[r + 2] * stride;
    const int8_t* v3 = codes + rows[r + 3] * stride;
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (uint32_t b = 0; b < blocks; ++b) {
      const size_t at = size_t{b} * kBlockDims;
      const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + at));
      a0 = VnniStep256(a0, v0 + at, q);
      a1 = VnniStep256(a1, v1 + at, q);
      a2 = VnniStep256(a2, v2 + at, q);
      a3 = VnniStep256(a3, v3 + at, q);
    }
    out[r] = Lanes256(a0) - bias;
    out[r + 1] = Lanes256(a1) - bias;
    out[r + 2] = Lanes256(a2) - bias;
    out[r + 3] = Lanes256(a3) - bias;
  }
  for (; r < count; ++r) {
    const int8_t* v = codes + rows[r] * stride;
    __m256i acc = _mm256_setzero_si256();
    for (uint32_t b = 0; b < blocks; ++b) {
      const size_t at = size_t{b} * kBlockDims;
      acc = VnniStep256(acc, v + at,
                        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + at)));
    }
    out[r] = Lanes256(acc) - bias;
  }
}

__attribute__((target("avx512f,avx512bw,avx512vnni"))) void Int8DotBatchAvx512Vnni(
    const int8_t* codes, size_t stride, const uint32_t* rows, size_t count, const int8_t* query,
    uint32_t padded_dim, int32_t* out) {
  constexpr uint32_t kWide = 2 * kBlockDims;
  const uint32_t wide_blocks = padded_dim / kWide;
  // padded_dim is a multiple of 32: at most one half-width block is left.
  const __mmask64 tail = padded_dim % kWide == 0 ? 0 : __mmask64{0xFFFFFFFF};
  const size_t tail_at = size_t{wide_blocks} * kWide;
  const __m512i tail_q = _mm512_maskz_loadu_epi8(tail, query + tail_at);
  const int32_t bias = QueryBias(query, padded_dim);
  size_t r = 0;
  for (; r + 4 <= count; r += 4) {
    if (r + kPrefetchRows + 4 <= count) {
      for (size_t k = 0; k < 4; ++k)
        PrefetchRow(codes + rows[r + kPrefetchRows + k] * stride, padded_dim);
    }
    const int8_t* v0 = codes + rows[r] * stride;
    const int8_t* v1 = codes + rows[r + 1] * stride;
    const int8_t* v2 = codes + rows[r + 2] * stride;
    const int8_t* v3 = codes + rows[r + 3] * stride;
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (uint32_t b = 0; b < wide_blocks; ++b) {
      const size_t at = size_t{b} * kWide;
      const __m512i q = _mm512_loadu_si512(query + at);
      a0 = VnniStep512(a0, v0 + at, q);
      a1 = VnniStep512(a1, v1 + at, q);
      a2 = VnniStep512(a2, v2 + at, q);
      a3 = VnniStep512(a3, v3 + at, q);
    }
    if (tail != 0) {
      a0 = VnniTail512(a0, v0 + tail_at, tail, tail_q);
      a1 = VnniTail512(a1, v1 + tail_at, tail, tail_q);
      a2 = VnniTail512(a2, v2 + tail_at, tail, tail_q);
      a3 = VnniTail512(a3, v3 + tail_at, tail, tail_q);
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + r),
                     _mm_sub_epi32(Lanes512x4(a0, a1, a2, a3), _mm_set1_epi32(bias)));
  }
  for (; r < count; ++r) {
    const int8_t* v = codes + rows[r] * stride;
    __m512i acc = _mm512_setzero_si512();
    for (uint32_t b = 0; b < wide_blocks; ++b) {
      const size_t at = size_t{b} * kWide;
      acc = VnniStep512(acc, v + at, _mm512_loadu_si512(query + at));
    }
    if (tail != 0) acc = VnniTail512(acc, v + tail_at, tail, tail_q);
    out[r] = Lanes512(acc) - bias;
  }
}

}  // namespace ella::engine::kernels
