#include "code_kernels.h"

#include <immintrin.h>

#include <cstdlib>

namespace ella::engine::kernels {
namespace {

inline uint32_t Nibble(const uint8_t* codes, uint32_t i) {
  const uint8_t byte = codes[(i / kBlockDims) * (kBlockDims / 2) + (i % (kBlockDims / 2))];
  return (i % kBlockDims) < kBlockDims / 2 ? (byte & 0x0F) : (byte >> 4);
}

}  // namespace

double FloatDotErrorFactor(uint32_t padded_dim) {
  // The AVX2 path keeps 32 float partial sums of padded_dim / 32 terms each, then adds them
  // pairwise in 5 steps and converts to double: (n / 32 + 6) roundings of 2^-24 each, doubled
  // for margin. The portable path sums in double and is far inside this.
  return (static_cast<double>(padded_dim) / 32.0 + 6.0) * 0x1p-23;
}

void NibbleDotBatchPortable(const uint8_t* codes, size_t stride, const uint32_t* rows,
                            size_t count, const int8_t* query, uint32_t padded_dim, int32_t* out) {
  for (size_t r = 0; r < count; ++r) {
    const uint8_t* v = codes + rows[r] * stride;
    int32_t sum = 0;
    for (uint32_t i = 0; i < padded_dim; ++i) sum += static_cast<int32_t>(Nibble(v, i)) * query[i];
    out[r] = sum;
  }
}

FloatDots FloatDotPortable(const uint8_t* nibbles, const int8_t* residual, const float* query,
                           uint32_t padded_dim) {
  FloatDots dots;
  for (uint32_t i = 0; i < padded_dim; ++i) {
    dots.nibbles += static_cast<double>(Nibble(nibbles, i)) * query[i];
    dots.residual += static_cast<double>(residual[i]) * query[i];
  }
  return dots;
}

bool HasAvx2() {
  static const bool has = [] {
    if (const char* off = std::getenv("ELLA_DISABLE_SIMD"); off != nullptr && off[0] == '1') {
      return false;
    }
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}

__attribute__((target("avx2"))) void NibbleDotBatchAvx2(const uint8_t* codes, size_t stride,
                                                        const uint32_t* rows, size_t count,
                                                        const int8_t* query, uint32_t padded_dim,
                                                        int32_t* out) {
  const __m256i low_mask = _mm256_set1_epi8(0x0F);
  const __m256i ones = _mm256_set1_epi16(1);
  const uint32_t blocks = padded_dim / kBlockDims;
  for (size_t r = 0; r < count; ++r) {
    const uint8_t* v = codes + rows[r] * stride;
    if (r + 2 < count) _mm_prefetch(reinterpret_cast<const char*>(codes + rows[r + 2] * stride),
                                    _MM_HINT_T0);
    __m256i acc = _mm256_setzero_si256();
    for (uint32_t b = 0; b < blocks; ++b) {
      const __m256i packed = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + b * 32));
      const __m256i lo = _mm256_and_si256(packed, low_mask);
      const __m256i hi = _mm256_and_si256(_mm256_srli_epi16(packed, 4), low_mask);
      const __m256i q_lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + b * 64));
      const __m256i q_hi =
          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + b * 64 + 32));
      // Nibbles <= 15 and |q| <= 127: each 16-bit pair sum is at most 3810, no saturation.
      const __m256i pairs =
          _mm256_add_epi16(_mm256_maddubs_epi16(lo, q_lo), _mm256_maddubs_epi16(hi, q_hi));
      acc = _mm256_add_epi32(acc, _mm256_madd_epi16(pairs, ones));
    }
    const __m128i sum4 =
        _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
    const __m128i sum2 = _mm_add_epi32(sum4, _mm_unpackhi_epi64(sum4, sum4));
    const __m128i sum1 = _mm_add_epi32(sum2, _mm_shuffle_epi32(sum2, 1));
    out[r] = _mm_cvtsi128_si32(sum1);
  }
}

namespace {

__attribute__((target("avx2,fma"))) inline float HorizontalSum(__m256 a, __m256 b, __m256 c,
                                                              __m256 d) {
  const __m256 s = _mm256_add_ps(_mm256_add_ps(a, b), _mm256_add_ps(c, d));
  const __m128 s4 = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
  const __m128 s2 = _mm_add_ps(s4, _mm_movehl_ps(s4, s4));
  return _mm_cvtss_f32(_mm_add_ss(s2, _mm_shuffle_ps(s2, s2, 1)));
}

__attribute__((target("avx2,fma"))) inline __m256 BytesToFloats(__m128i eight_bytes_low,
                                                                bool is_signed) {
  return _mm256_cvtepi32_ps(is_signed ? _mm256_cvtepi8_epi32(eight_bytes_low)
                                      : _mm256_cvtepu8_epi32(eight_bytes_low));
}

}  // namespace

__attribute__((target("avx2,fma"))) FloatDots FloatDotAvx2(const uint8_t* nibbles,
                                                           const int8_t* residual,
                                                           const float* query,
                                                           uint32_t padded_dim) {
  __m256 n[4] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps(),
                 _mm256_setzero_ps()};
  __m256 c[4] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps(),
                 _mm256_setzero_ps()};
  const __m128i low_mask = _mm_set1_epi8(0x0F);
  for (uint32_t b = 0; b < padded_dim / kBlockDims; ++b) {
    const float* q = query + b * kBlockDims;
    const int8_t* res = residual + b * kBlockDims;
    for (int half = 0; half < 2; ++half) {
      const __m128i packed =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(nibbles + b * 32 + half * 16));
      const __m128i lo = _mm_and_si128(packed, low_mask);
      const __m128i hi = _mm_and_si128(_mm_srli_epi16(packed, 4), low_mask);
      // lo holds dimensions half*16 + [0, 16), hi the same plus 32.
      for (int part = 0; part < 2; ++part) {
        const __m128i lo8 = part == 0 ? lo : _mm_srli_si128(lo, 8);
        const __m128i hi8 = part == 0 ? hi : _mm_srli_si128(hi, 8);
        const int d = half * 16 + part * 8;
        const int slot = half * 2 + part;
        n[slot] = _mm256_fmadd_ps(BytesToFloats(lo8, false), _mm256_loadu_ps(q + d), n[slot]);
        n[slot] = _mm256_fmadd_ps(BytesToFloats(hi8, false), _mm256_loadu_ps(q + d + 32), n[slot]);
      }
    }
    for (int part = 0; part < 8; ++part) {
      const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(res + part * 8));
      c[part % 4] =
          _mm256_fmadd_ps(BytesToFloats(bytes, true), _mm256_loadu_ps(q + part * 8), c[part % 4]);
    }
  }
  return FloatDots{HorizontalSum(n[0], n[1], n[2], n[3]), HorizontalSum(c[0], c[1], c[2], c[3])};
}

NibbleDotBatchFn NibbleDotBatch() {
  return HasAvx2() ? &NibbleDotBatchAvx2 : &NibbleDotBatchPortable;
}

FloatDotFn FloatDot() { return HasAvx2() ? &FloatDotAvx2 : &FloatDotPortable; }

}  // namespace ella::engine::kernels
