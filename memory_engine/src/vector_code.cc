#include "vector_code.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ella::engine {
namespace {

/// Margin for the rounding of the bound arithmetic itself (all in double over values <= a few
/// thousand): far below any quantisation error, far above double rounding.
constexpr double kSlack = 1e-9;

/// A float no smaller than the (non-negative) double.
float RoundUp(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) >= v ? f : std::nextafter(f, INFINITY);
}

void SetNibble(uint8_t* codes, uint32_t i, uint8_t value) {
  uint8_t& byte = codes[(i / kernels::kBlockDims) * (kernels::kBlockDims / 2) +
                        (i % (kernels::kBlockDims / 2))];
  if ((i % kernels::kBlockDims) < kernels::kBlockDims / 2) {
    byte = static_cast<uint8_t>((byte & 0xF0) | value);
  } else {
    byte = static_cast<uint8_t>((byte & 0x0F) | (value << 4));
  }
}

double ReferenceNorm(std::span<const float> x) {
  double sum = 0.0;
  for (float v : x) sum += static_cast<double>(v) * v;
  return std::sqrt(sum);
}

/// The rounding of the double arithmetic in the bounds (sums of up to 8192 terms, ~1e-12
/// relative), generously: it is dwarfed by the quantisation error anyway.
double ArithmeticSlack(const CodeQuery& q, const CodeParams& p) {
  return 1e-9 * (std::abs(p.offset) * q.abs_sum + q.norm * (p.step4 * p.codes4_norm + p.norm));
}

/// cos(q, x) = q'.x / ||x|| + (q / ||q|| - q').x / ||x||, and the second term is at most
/// ||q / ||q|| - q'|| (CodeQuery::unit_error). Any non-finite step gives the trivial bracket.
Bounds ToCosine(const CodeQuery& q, double dot, double error, double norm) {
  const double lo = (dot - error) / norm - q.unit_error - kSlack;
  const double hi = (dot + error) / norm + q.unit_error + kSlack;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return Bounds{-1.0 - kSlack, 1.0 + kSlack};
  return Bounds{lo, hi};
}

}  // namespace

CodeParams EncodeVector(const CodeLayout& layout, std::span<const float> x, uint8_t* nibbles,
                        int8_t* residual) {
  std::memset(nibbles, 0, layout.nibble_bytes());
  std::memset(residual, 0, layout.residual_bytes());
  CodeParams p;
  p.norm = ReferenceNorm(x);
  if (p.norm == 0.0 || x.empty()) return p;
  const auto [min_it, max_it] = std::minmax_element(x.begin(), x.end());
  p.offset = *min_it;
  // In double: max - min of finite floats can overflow float.
  p.step4 = static_cast<float>((static_cast<double>(*max_it) - *min_it) / 15.0);
  std::vector<double> r(x.size());
  double codes_norm = 0.0, error4 = 0.0, max_residual = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    int u = 0;
    if (p.step4 > 0.0f) {
      u = static_cast<int>(std::lround((static_cast<double>(x[i]) - p.offset) / p.step4));
      u = std::clamp(u, 0, 15);
    }
    SetNibble(nibbles, static_cast<uint32_t>(i), static_cast<uint8_t>(u));
    codes_norm += static_cast<double>(u) * u;
    r[i] = static_cast<double>(x[i]) - (static_cast<double>(p.offset) +
                                        static_cast<double>(p.step4) * u);
    error4 += r[i] * r[i];
    max_residual = std::max(max_residual, std::abs(r[i]));
  }
  p.codes4_norm = RoundUp(std::sqrt(codes_norm) * (1 + 1e-12));
  p.error4 = RoundUp(std::sqrt(error4) * (1 + 1e-9) + 1e-30);
  p.step8 = static_cast<float>(max_residual / 127.0);
  double error8 = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    int c = 0;
    if (p.step8 > 0.0f) c = std::clamp(static_cast<int>(std::lround(r[i] / p.step8)), -127, 127);
    residual[i] = static_cast<int8_t>(c);
    const double e = r[i] - static_cast<double>(p.step8) * c;
    error8 += e * e;
  }
  p.error8 = RoundUp(std::sqrt(error8) * (1 + 1e-9) + 1e-30);
  return p;
}

CodeQuery::CodeQuery(const CodeLayout& layout, std::span<const float> q)
    : values(layout.padded_dim, 0.0f), quantized(layout.padded_dim, 0) {
  const double query_norm = ReferenceNorm(q);
  zero = query_norm == 0.0;
  if (zero) return;
  // Scaled to unit length: cosines do not change, and no float sum can overflow.
  double unit = 0.0, max_abs = 0.0;
  for (size_t i = 0; i < q.size(); ++i) {
    const double exact = q[i] / query_norm;
    values[i] = static_cast<float>(exact);
    unit += (exact - values[i]) * (exact - values[i]);
  }
  unit_error = std::sqrt(unit) * (1 + 1e-9) + 1e-30;
  for (float v : values) {
    sum += v;
    abs_sum += std::abs(static_cast<double>(v));
    max_abs = std::max(max_abs, std::abs(static_cast<double>(v)));
  }
  norm = ReferenceNorm(values);
  quant_step = max_abs / 127.0;
  double error = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const long c = quant_step > 0.0 ? std::lround(values[i] / quant_step) : 0;
    quantized[i] = static_cast<int8_t>(std::clamp(c, -127L, 127L));
    const double e = values[i] - quant_step * quantized[i];
    error += e * e;
  }
  quant_error = std::sqrt(error) * (1 + 1e-9) + 1e-30;
  float_error_factor = kernels::FloatDotErrorFactor(layout.padded_dim);
}

Bounds Level1Bounds(const CodeQuery& q, const CodeParams& p, int32_t quantized_dot) {
  if (p.norm == 0.0 || q.zero) return Bounds{0.0, 0.0};
  // q.x4 = a * sum(q) + s * sum(q_i u_i), and sum(q_i u_i) = sigma * dot + sum(delta_i u_i).
  const double dot = p.offset * q.sum + p.step4 * q.quant_step * quantized_dot;
  const double error =
      p.step4 * q.quant_error * p.codes4_norm + q.norm * p.error4 + ArithmeticSlack(q, p);
  return ToCosine(q, dot, error, p.norm);
}

Bounds Level2Bounds(const CodeQuery& q, const CodeParams& p, const uint8_t* nibbles,
                    const int8_t* residual) {
  if (p.norm == 0.0 || q.zero) return Bounds{0.0, 0.0};
  const kernels::FloatDots dots =
      kernels::FloatDot()(nibbles, residual, q.values.data(), static_cast<uint32_t>(q.values.size()));
  const double dot = p.offset * q.sum + p.step4 * dots.nibbles + p.step8 * dots.residual;
  // Rounding of the float sums: at most factor * sum|term| <= factor * ||q|| * ||codes||, with
  // ||c|| <= 127 * sqrt(dim).
  const double rounding =
      q.float_error_factor * q.norm *
      (p.step4 * p.codes4_norm + p.step8 * 127.0 * std::sqrt(static_cast<double>(q.values.size())));
  const double error = q.norm * p.error8 + rounding + ArithmeticSlack(q, p);
  return ToCosine(q, dot, error, p.norm);
}

}  // namespace ella::engine
