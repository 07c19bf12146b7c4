// Plain 2D/3D geometry of the simulated town: world right-handed, z up, metres.
#pragma once

#include <cmath>

namespace ella::sim {

struct Vec2 {
  double x = 0;
  double y = 0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(Vec2 a, double s) { return {a.x * s, a.y * s}; }
inline double Distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// An axis-aligned rectangle [min, max].
struct Rect {
  Vec2 min;
  Vec2 max;

  bool Contains(Vec2 p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
  }
  Rect Inflated(double by) const { return {{min.x - by, min.y - by}, {max.x + by, max.y + by}}; }
  Vec2 Centre() const { return {(min.x + max.x) / 2, (min.y + max.y) / 2}; }
  // Distance from p to the rectangle (0 inside).
  double DistanceTo(Vec2 p) const {
    const double dx = std::fmax(std::fmax(min.x - p.x, 0.0), p.x - max.x);
    const double dy = std::fmax(std::fmax(min.y - p.y, 0.0), p.y - max.y);
    return std::hypot(dx, dy);
  }
};

// The point of segment [a, b] nearest to p.
inline Vec2 NearestOnSegment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.x * ab.x + ab.y * ab.y;
  if (len2 <= 0) return a;
  const double t = ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2;
  return a + ab * (t < 0 ? 0 : t > 1 ? 1 : t);
}
inline double SegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  return Distance(p, NearestOnSegment(p, a, b));
}

inline constexpr double kPi = 3.14159265358979323846;
inline double Radians(double degrees) { return degrees * kPi / 180.0; }

}  // namespace ella::sim
