#pragma once
// The closest point on a segment: shared by the box clearance and the road queries.

#include "sim/geometry/vec.hpp"

namespace erm::sim {

// Parameter u in [0, 1] of the point of segment a->b closest to p (0 for a degenerate segment).
inline double closest_parameter(Vec2 a, Vec2 b, Vec2 p) noexcept {
  const Vec2 d = b - a;
  const double len2 = norm_squared(d);
  if (len2 <= 0.0) return 0.0;
  const double u = dot(p - a, d) / len2;
  return u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
}

inline double point_segment_distance(Vec2 a, Vec2 b, Vec2 p) noexcept {
  return norm(p - (a + closest_parameter(a, b, p) * (b - a)));
}

}  // namespace erm::sim
