#pragma once

// Compact in-memory codes of embedding vectors with provable error bounds (DESIGN section 5).
// A vector x is stored as
//   level 1: 4-bit codes u with a per-vector offset a and step s: x4_i = a + s * u_i
//   level 2: int8 codes c of the residual with step s8:          x8_i = x4_i + s8 * c_i
// plus ||x|| and upper bounds on ||x - x4|| and ||x - x8||. By Cauchy-Schwarz, q.x lies within
// ||q|| * ||x - xL|| of q.xL, so a scan of level-1 codes brackets every cosine, level 2 narrows
// the few brackets that matter, and only events that can still change the answer are read in
// full. Level 1 costs dim / 2 bytes per vector, level 2 dim bytes.
#include <cstdint>
#include <span>
#include <vector>

#include "code_kernels.h"

namespace ella::engine {

/// Per-vector parameters of the codes.
struct CodeParams {
  float offset = 0.0f;  ///< a
  float step4 = 0.0f;   ///< s
  float step8 = 0.0f;   ///< s8
  float codes4_norm = 0.0f;  ///< >= ||u||, bounds the query quantisation error
  double norm = 0.0;    ///< ||x|| computed as the reference scorer does (0: cosine is 0)
  float error4 = 0.0f;  ///< >= ||x - x4||
  float error8 = 0.0f;  ///< >= ||x - x8||
};

/// Bytes per vector of one modality.
struct CodeLayout {
  uint32_t dim = 0;
  uint32_t padded_dim = 0;  ///< dim rounded up to kernels::kBlockDims

  explicit CodeLayout(uint32_t d = 0)
      : dim(d), padded_dim((d + kernels::kBlockDims - 1) / kernels::kBlockDims * kernels::kBlockDims) {}
  size_t nibble_bytes() const { return padded_dim / 2; }
  size_t residual_bytes() const { return padded_dim; }
};

/// Encodes `x` (layout.dim values) into nibbles (nibble_bytes) and residual (residual_bytes).
CodeParams EncodeVector(const CodeLayout& layout, std::span<const float> x, uint8_t* nibbles,
                        int8_t* residual);

/// A query vector prepared for the kernels of one modality: q' = q / ||q|| in float.
struct CodeQuery {
  std::vector<float> values;  ///< q', padded with zeros
  std::vector<int8_t> quantized;  ///< round(values / quant_step), for level-1 scans
  double quant_step = 0.0;        ///< sigma
  double quant_error = 0.0;       ///< >= ||values - sigma * quantized||
  double sum = 0.0;               ///< sum of values
  double abs_sum = 0.0;           ///< sum of |values|
  double norm = 0.0;              ///< ||q'||, 1 up to rounding
  double unit_error = 0.0;        ///< >= ||q / ||q|| - q'||
  double float_error_factor = 0.0;
  bool zero = false;              ///< q = 0: every cosine is 0

  CodeQuery(const CodeLayout& layout, std::span<const float> q);
};

/// An interval that contains a cosine.
struct Bounds {
  double lo = 0.0;
  double hi = 0.0;
};

/// Cosine bounds from the level-1 integer dot product sum(u_i * quantized_i).
Bounds Level1Bounds(const CodeQuery& q, const CodeParams& p, int32_t quantized_dot);
/// Cosine bounds from level 2: reads the vector's codes (tighter than level 1).
Bounds Level2Bounds(const CodeQuery& q, const CodeParams& p, const uint8_t* nibbles,
                    const int8_t* residual);

}  // namespace ella::engine
