#include "index/vector_code.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ella::engine {
namespace {

constexpr double kSlack = kCosineSlack;

/// A float no smaller than the (non-negative) double.
float RoundUp(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) >= v ? f : std::nextafter(f, INFINITY);
}

double ReferenceNorm(std::span<const float> x) {
  double sum = 0.0;
  for (float v : x) sum += static_cast<double>(v) * v;
  return std::sqrt(sum);
}

/// cos(q, x) = q'.x / ||x|| + (q / ||q|| - q').x / ||x||, and the second term is at most
/// ||q / ||q|| - q'|| (CodeQuery::unit_error). Any non-finite step gives the trivial bracket.
Bounds ToCosine(const CodeQuery& q, double dot, double error, double norm) {
  const double lo = (dot - error) / norm - q.unit_error - kSlack;
  const double hi = (dot + error) / norm + q.unit_error + kSlack;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return Bounds{-1.0 - kSlack, 1.0 + kSlack};
  return Bounds{lo, hi};
}

/// The rounding of the double arithmetic in the bounds (~1e-13 relative), generously.
double ArithmeticSlack(const CodeQuery& q, const CodeParams& p) {
  return 1e-9 * q.norm * (p.step * p.codes_norm + p.norm);
}

}  // namespace

CodeParams EncodeVector(const CodeLayout& layout, std::span<const float> x, int8_t* codes) {
  std::memset(codes, 0, layout.code_bytes());
  CodeParams p;
  p.norm = ReferenceNorm(x);
  if (p.norm == 0.0) return p;
  p.inverse_norm = 1.0 / p.norm;
  double max_abs = 0.0;
  for (float v : x) max_abs = std::max(max_abs, std::abs(static_cast<double>(v)));
  p.step = static_cast<float>(max_abs / 127.0);
  if (p.step == 0.0f) {  // every value is subnormal: the codes stay 0, the error is all of x
    p.error = RoundUp(p.norm * (1 + 1e-9) + 1e-300);
    return p;
  }
  const double inverse = 1.0 / p.step;
  double codes_norm = 0.0, error = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double c = std::clamp(std::nearbyint(x[i] * inverse), -127.0, 127.0);
    codes[i] = static_cast<int8_t>(c);
    codes_norm += c * c;
    const double e = static_cast<double>(x[i]) - static_cast<double>(p.step) * c;
    error += e * e;
  }
  p.codes_norm = RoundUp(std::sqrt(codes_norm) * (1 + 1e-12));
  p.error = RoundUp(std::sqrt(error) * (1 + 1e-9) + 1e-300);
  return p;
}

CodeQuery::CodeQuery(const CodeLayout& layout, std::span<const float> q)
    : values(layout.padded_dim, 0.0f), quantized(layout.padded_dim, 0) {
  float_error_factor = kernels::FloatDotErrorFactor(layout.padded_dim);
  const double query_norm = ReferenceNorm(q);
  zero = query_norm == 0.0;
  if (zero) return;
  // Scaled to unit length: cosines do not change, and no float sum can overflow.
  double unit = 0.0, max_abs = 0.0;
  for (size_t i = 0; i < q.size(); ++i) {
    const double exact = q[i] / query_norm;
    values[i] = static_cast<float>(exact);
    unit += (exact - values[i]) * (exact - values[i]);
    max_abs = std::max(max_abs, std::abs(static_cast<double>(values[i])));
  }
  unit_error = std::sqrt(unit) * (1 + 1e-9) + 1e-300;
  norm = ReferenceNorm(values);
  quant_step = max_abs / 127.0;
  double error = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const double c = std::clamp(std::nearbyint(values[i] / quant_step), -127.0, 127.0);
    quantized[i] = static_cast<int8_t>(c);
    const double e = values[i] - quant_step * c;
    error += e * e;
  }
  quant_error = std::sqrt(error) * (1 + 1e-9) + 1e-300;
}

Bounds Level2Bounds(const CodeQuery& q, const CodeParams& p, const int8_t* codes) {
  if (p.norm == 0.0 || q.zero) return Bounds{0.0, 0.0};
  const double dot =
      static_cast<double>(p.step) *
      kernels::FloatDot()(codes, q.values.data(), static_cast<uint32_t>(q.values.size()));
  // The float sum's rounding: at most factor * sum |c_i q'_i| <= factor * ||c|| * ||q'||.
  const double rounding = q.float_error_factor * p.step * p.codes_norm * q.norm;
  const double error = q.norm * p.error + rounding + ArithmeticSlack(q, p);
  return ToCosine(q, dot, error, p.norm);
}

}  // namespace ella::engine
