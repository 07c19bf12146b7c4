#pragma once

// Dot-product kernels over int8 vector codes (vector_code.h): a portable path and, chosen at
// run time, AVX2, AVX-VNNI and AVX-512 VNNI paths. Code rows are padded to kBlockDims values
// with zeros. Every path of Int8DotBatch computes the same exact integers.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ella::engine::kernels {

/// Values per SIMD block; padded dimensions are multiples of it.
inline constexpr uint32_t kBlockDims = 32;

/// Exact integer dot products codes_r . query (int8 both, |values| <= 127) for `count` rows:
/// row r starts at codes + rows[r] * stride.
using Int8DotBatchFn = void (*)(const int8_t* codes, size_t stride, const uint32_t* rows,
                                size_t count, const int8_t* query, uint32_t padded_dim,
                                int32_t* out);

/// codes . query for a float query. The absolute error is at most
/// FloatDotErrorFactor(padded_dim) times sum |codes_i * query_i|.
using FloatDotFn = double (*)(const int8_t* codes, const float* query, uint32_t padded_dim);

/// The relative error bound of FloatDotFn over padded_dim terms (covers both paths).
double FloatDotErrorFactor(uint32_t padded_dim);

/// The instruction sets of the int8 kernel, weakest first.
enum class KernelPath { kPortable, kAvx2, kAvxVnni, kAvx512Vnni };

/// "portable", "avx2", "avx-vnni", "avx512-vnni".
const char* KernelPathName(KernelPath path);

/// The paths this CPU runs, weakest first (portable always).
std::vector<KernelPath> AvailablePaths();

/// The path Int8DotBatch uses: the strongest available, or the one the environment names:
/// ELLA_SIMD=portable|avx2|avx-vnni|avx512-vnni (an unavailable one falls back to the strongest
/// available below it; an unknown name means the strongest), ELLA_DISABLE_SIMD=1 meaning portable.
KernelPath ActivePath();

/// The kernels of the active path (FloatDot: AVX2 unless the active path is portable).
Int8DotBatchFn Int8DotBatch();
FloatDotFn FloatDot();

/// One path's int8 kernel, for tests and benchmarks that compare them; the path must be
/// available.
Int8DotBatchFn Int8DotBatchFor(KernelPath path);

/// The paths one by one.
void Int8DotBatchPortable(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                          const int8_t* query, uint32_t padded_dim, int32_t* out);
void Int8DotBatchAvx2(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                      const int8_t* query, uint32_t padded_dim, int32_t* out);
void Int8DotBatchAvxVnni(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                         const int8_t* query, uint32_t padded_dim, int32_t* out);
void Int8DotBatchAvx512Vnni(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                            const int8_t* query, uint32_t padded_dim, int32_t* out);
double FloatDotPortable(const int8_t* codes, const float* query, uint32_t padded_dim);
double FloatDotAvx2(const int8_t* codes, const float* query, uint32_t padded_dim);

}  // namespace ella::engine::kernels
