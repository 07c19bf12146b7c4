#pragma once

// Compact in-memory codes of embedding vectors with provable error bounds (DESIGN section 5).
// A vector x is stored as int8 codes c with a per-vector step s (x ~ s * c), together with ||x||
// and an upper bound on ||x - s * c||. By Cauchy-Schwarz q.x lies within ||q|| * ||x - s * c|| of
// s * (q.c), so a scan of the codes brackets every cosine, and only events whose bracket can
// still change the answer are read in full from RocksDB. Codes cost one byte per dimension.
//
// Two brackets come from the same codes:
//   level 1: the query quantised to int8 too, integer SIMD dot products (the bulk scan);
//   level 2: the float query, which removes the query's quantisation error (a few candidates).
#include <cstdint>
#include <span>
#include <vector>

#include "index/code_kernels.h"

namespace ella::engine {

/// Per-vector parameters of the codes.
struct CodeParams {
  float step = 0.0f;          ///< s: x_i ~ s * c_i
  float codes_norm = 0.0f;    ///< >= ||c||
  float error = 0.0f;         ///< >= ||x - s * c||
  double norm = 0.0;          ///< ||x|| computed as the reference scorer does (0: cosine is 0)
  double inverse_norm = 0.0;  ///< 1 / norm (0 when norm is 0)
};

/// Bytes per vector of one modality.
struct CodeLayout {
  uint32_t dim = 0;
  uint32_t padded_dim = 0;  ///< dim rounded up to kernels::kBlockDims

  explicit CodeLayout(uint32_t d = 0)
      : dim(d),
        padded_dim((d + kernels::kBlockDims - 1) / kernels::kBlockDims * kernels::kBlockDims) {}
  size_t code_bytes() const { return padded_dim; }
};

/// Encodes `x` (layout.dim values) into `codes` (layout.code_bytes()).
CodeParams EncodeVector(const CodeLayout& layout, std::span<const float> x, int8_t* codes);

/// A query vector prepared for the kernels of one modality: q' = q / ||q|| in float.
struct CodeQuery {
  std::vector<float> values;      ///< q', padded with zeros
  std::vector<int8_t> quantized;  ///< round(q' / quant_step), for level-1 scans
  double quant_step = 0.0;        ///< sigma
  double quant_error = 0.0;       ///< >= ||q' - sigma * quantized||
  double norm = 0.0;              ///< ||q'||, 1 up to rounding
  double unit_error = 0.0;        ///< >= ||q / ||q|| - q'||
  double float_error_factor = 0.0;
  bool zero = false;  ///< q = 0: every cosine is 0

  CodeQuery(const CodeLayout& layout, std::span<const float> q);
};

/// An interval that contains a cosine.
struct Bounds {
  double lo = 0.0;
  double hi = 0.0;
};

/// Margin for the rounding of the bound arithmetic itself and of the reference scorer's own
/// cosine: far below any quantisation error, far above double rounding.
inline constexpr double kCosineSlack = 1e-9;

/// Level-1 cosine bounds from the integer dot product quantized . c (inline: the bulk scan
/// calls it once per candidate and modality).
inline Bounds Level1Bounds(const CodeQuery& q, const CodeParams& p, int32_t quantized_dot) {
  if (p.norm == 0.0 || q.zero) return Bounds{0.0, 0.0};
  // q'.(s c) = s * (sigma * dot + delta . c) with |delta . c| <= ||delta|| * ||c||, and
  // |q'.(x - s c)| <= ||q'|| * error. Multiplying by 1 / ||x|| instead of dividing moves the
  // result by ~1e-16, inside kCosineSlack.
  const double step = p.step;
  const double dot = step * q.quant_step * quantized_dot * p.inverse_norm;
  const double error =
      (step * q.quant_error * p.codes_norm + q.norm * p.error) * p.inverse_norm * (1 + 1e-9) +
      q.unit_error + kCosineSlack;
  return Bounds{dot - error, dot + error};
}
/// Level-2 cosine bounds: reads the codes again with the float query (tighter than level 1).
Bounds Level2Bounds(const CodeQuery& q, const CodeParams& p, const int8_t* codes);

}  // namespace ella::engine
