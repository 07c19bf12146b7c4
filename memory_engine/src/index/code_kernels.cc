#include "index/code_kernels.h"

#include <cpuid.h>
#include <immintrin.h>

#include <cstdlib>
#include <cstring>

#include "ella/engine/index/kernel_path.h"

namespace ella::engine::kernels {

double FloatDotErrorFactor(uint32_t padded_dim) {
  // The AVX2 path keeps 32 float partial sums of padded_dim / 32 terms each, then adds them in
  // 5 steps: (n / 32 + 6) roundings of 2^-24 each at most, doubled for margin. The portable
  // path sums in double and is far inside this.
  return (static_cast<double>(padded_dim) / 32.0 + 6.0) * 0x1p-23;
}

void Int8DotBatchPortable(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                          const int8_t* query, uint32_t padded_dim, int32_t* out) {
  for (size_t r = 0; r < count; ++r) {
    const int8_t* v = codes + rows[r] * stride;
    int32_t sum = 0;
    for (uint32_t i = 0; i < padded_dim; ++i) sum += int32_t{v[i]} * query[i];
    out[r] = sum;
  }
}

double FloatDotPortable(const int8_t* codes, const float* query, uint32_t padded_dim) {
  double sum = 0.0;
  for (uint32_t i = 0; i < padded_dim; ++i) sum += static_cast<double>(codes[i]) * query[i];
  return sum;
}

namespace {

/// AVX-VNNI is CPUID leaf 7, sub-leaf 1, EAX bit 4; asked directly because Clang 14's
/// __builtin_cpu_supports does not know it. Its registers are AVX's, which the caller checks.
bool HasAvxVnni() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  return __get_cpuid_count(7, 1, &eax, &ebx, &ecx, &edx) != 0 && (eax & (1u << 4)) != 0;
}

/// An unknown name means the strongest path.
KernelPath ParsePath(const char* name) {
  for (const KernelPath path : {KernelPath::kPortable, KernelPath::kAvx2, KernelPath::kAvxVnni}) {
    if (std::strcmp(name, KernelPathName(path)) == 0) return path;
  }
  return KernelPath::kAvx512Vnni;
}

/// |c| times q with c's sign, summed in pairs: maddubs wants one unsigned operand. |values| <=
/// 127, so a 16-bit pair sum is at most 32258 and never saturates.
__attribute__((target("avx2"))) inline __m256i DotStep(__m256i acc, const int8_t* codes,
                                                       __m256i q) {
  const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(codes));
  const __m256i pairs = _mm256_maddubs_epi16(_mm256_abs_epi8(c), _mm256_sign_epi8(q, c));
  return _mm256_add_epi32(acc, _mm256_madd_epi16(pairs, _mm256_set1_epi16(1)));
}

__attribute__((target("avx2"))) inline int32_t Sum(__m256i acc) {
  const __m128i sum4 = _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
  const __m128i sum2 = _mm_add_epi32(sum4, _mm_unpackhi_epi64(sum4, sum4));
  return _mm_cvtsi128_si32(_mm_add_epi32(sum2, _mm_shuffle_epi32(sum2, 1)));
}

}  // namespace

__attribute__((target("avx2"))) void Int8DotBatchAvx2(const int8_t* codes, size_t stride,
                                                      const uint32_t* rows, size_t count,
                                                      const int8_t* query, uint32_t padded_dim,
                                                      int32_t* out) {
  const uint32_t blocks = padded_dim / kBlockDims;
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
      a0 = DotStep(a0, v0 + at, q);
      a1 = DotStep(a1, v1 + at, q);
      a2 = DotStep(a2, v2 + at, q);
      a3 = DotStep(a3, v3 + at, q);
    }
    out[r] = Sum(a0);
    out[r + 1] = Sum(a1);
    out[r + 2] = Sum(a2);
    out[r + 3] = Sum(a3);
  }
  for (; r < count; ++r) {
    const int8_t* v = codes + rows[r] * stride;
    __m256i acc = _mm256_setzero_si256();
    for (uint32_t b = 0; b < blocks; ++b) {
      const size_t at = size_t{b} * kBlockDims;
      acc = DotStep(acc, v + at, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query + at)));
    }
    out[r] = Sum(acc);
  }
}

__attribute__((target("avx2,fma"))) double FloatDotAvx2(const int8_t* codes, const float* query,
                                                        uint32_t padded_dim) {
  __m256 acc[4] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps(),
                   _mm256_setzero_ps()};
  for (uint32_t b = 0; b < padded_dim / kBlockDims; ++b) {
    for (int part = 0; part < 4; ++part) {
      const uint32_t at = b * kBlockDims + part * 8;
      const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes + at));
      const __m256 c = _mm256_cvtepi32_ps(_mm256_cvtepi8_epi32(bytes));
      acc[part] = _mm256_fmadd_ps(c, _mm256_loadu_ps(query + at), acc[part]);
    }
  }
  const __m256 s = _mm256_add_ps(_mm256_add_ps(acc[0], acc[1]), _mm256_add_ps(acc[2], acc[3]));
  const __m128 s4 = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
  const __m128 s2 = _mm_add_ps(s4, _mm_movehl_ps(s4, s4));
  return _mm_cvtss_f32(_mm_add_ss(s2, _mm_shuffle_ps(s2, s2, 1)));
}

const char* KernelPathName(KernelPath path) {
  switch (path) {
    case KernelPath::kPortable:
      return "portable";
    case KernelPath::kAvx2:
      return "avx2";
    case KernelPath::kAvxVnni:
      return "avx-vnni";
    case KernelPath::kAvx512Vnni:
      return "avx512-vnni";
  }
  return "unknown";
}

std::vector<KernelPath> AvailablePaths() {
  __builtin_cpu_init();
  std::vector<KernelPath> paths = {KernelPath::kPortable};
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2) paths.push_back(KernelPath::kAvx2);
  if (avx2 && HasAvxVnni()) paths.push_back(KernelPath::kAvxVnni);
  if (avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vnni")) {
    paths.push_back(KernelPath::kAvx512Vnni);
  }
  return paths;
}

KernelPath ActivePath() {
  static const KernelPath active = [] {
    const std::vector<KernelPath> paths = AvailablePaths();
    if (const char* off = std::getenv("ELLA_DISABLE_SIMD"); off != nullptr && off[0] == '1') {
      return KernelPath::kPortable;
    }
    const char* wanted = std::getenv("ELLA_SIMD");
    if (wanted == nullptr || wanted[0] == '\0') return paths.back();
    KernelPath chosen = KernelPath::kPortable;
    for (const KernelPath path : paths) {
      if (path <= ParsePath(wanted)) chosen = path;
    }
    return chosen;
  }();
  return active;
}

Int8DotBatchFn Int8DotBatchFor(KernelPath path) {
  switch (path) {
    case KernelPath::kPortable:
      return &Int8DotBatchPortable;
    case KernelPath::kAvx2:
      return &Int8DotBatchAvx2;
    case KernelPath::kAvxVnni:
      return &Int8DotBatchAvxVnni;
    case KernelPath::kAvx512Vnni:
      return &Int8DotBatchAvx512Vnni;
  }
  return &Int8DotBatchPortable;
}

Int8DotBatchFn Int8DotBatch() { return Int8DotBatchFor(ActivePath()); }

FloatDotFn FloatDot() {
  return ActivePath() == KernelPath::kPortable ? &FloatDotPortable : &FloatDotAvx2;
}

}  // namespace ella::engine::kernels

namespace ella::engine {

const char* ActiveKernelPathName() { return kernels::KernelPathName(kernels::ActivePath()); }

}  // namespace ella::engine
