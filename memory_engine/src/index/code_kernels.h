#pragma once

// Dot-product kernels over int8 vector codes (vector_code.h), with a portable path and an AVX2
// path chosen at run time. Code rows are padded to kBlockDims values with zeros.
#include <cstddef>
#include <cstdint>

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

/// The kernels for this CPU: AVX2 when it has it (and ELLA_DISABLE_SIMD is not 1), else
/// portable.
Int8DotBatchFn Int8DotBatch();
FloatDotFn FloatDot();

/// Both paths, for tests that compare them.
bool HasAvx2();
void Int8DotBatchPortable(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                          const int8_t* query, uint32_t padded_dim, int32_t* out);
void Int8DotBatchAvx2(const int8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                      const int8_t* query, uint32_t padded_dim, int32_t* out);
double FloatDotPortable(const int8_t* codes, const float* query, uint32_t padded_dim);
double FloatDotAvx2(const int8_t* codes, const float* query, uint32_t padded_dim);

}  // namespace ella::engine::kernels
