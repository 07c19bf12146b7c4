#pragma once

// Dot-product kernels over the compact vector codes (vector_code.h), with a portable path and an
// AVX2 path chosen at run time. Codes pack 64 dimensions into 32 bytes: byte j of a block holds
// dimension j in its low nibble and dimension j + 32 in its high nibble.
#include <cstddef>
#include <cstdint>

namespace ella::engine::kernels {

/// Dimensions per packed block; padded dimensions are multiples of it.
inline constexpr uint32_t kBlockDims = 64;

/// Exact sum over dimensions of nibble(codes, i) * query[i] (int8 query, padded_dim values) for
/// each of `count` vectors: vector r starts at codes + rows[r] * stride.
using NibbleDotBatchFn = void (*)(const uint8_t* codes, size_t stride, const uint32_t* rows,
                                  size_t count, const int8_t* query, uint32_t padded_dim,
                                  int32_t* out);

/// Sum of nibble(codes, i) * query[i] and of residual[i] * query[i] for a float query. The
/// result's absolute error is at most FloatDotErrorFactor(padded_dim) times the sum of
/// |term|, which the callers bound with Cauchy-Schwarz.
struct FloatDots {
  double nibbles = 0.0;
  double residual = 0.0;
};
using FloatDotFn = FloatDots (*)(const uint8_t* nibbles, const int8_t* residual,
                                 const float* query, uint32_t padded_dim);

/// The relative error bound of FloatDotFn over padded_dim terms (covers both paths).
double FloatDotErrorFactor(uint32_t padded_dim);

/// The kernels for this CPU: AVX2 when it has it, else portable.
NibbleDotBatchFn NibbleDotBatch();
FloatDotFn FloatDot();

/// Both paths, for tests that compare them.
void NibbleDotBatchPortable(const uint8_t* codes, size_t stride, const uint32_t* rows,
                            size_t count, const int8_t* query, uint32_t padded_dim, int32_t* out);
FloatDots FloatDotPortable(const uint8_t* nibbles, const int8_t* residual, const float* query,
                           uint32_t padded_dim);
bool HasAvx2();
void NibbleDotBatchAvx2(const uint8_t* codes, size_t stride, const uint32_t* rows, size_t count,
                        const int8_t* query, uint32_t padded_dim, int32_t* out);
FloatDots FloatDotAvx2(const uint8_t* nibbles, const int8_t* residual, const float* query,
                       uint32_t padded_dim);

}  // namespace ella::engine::kernels
