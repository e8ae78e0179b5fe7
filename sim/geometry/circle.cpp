#include "sim/geometry/circle.hpp"

#include <algorithm>
#include <cmath>

namespace erm::sim {

double signed_distance(const OrientedBox2& box, const Circle2& circle) noexcept {
  // In the box's frame the rectangle is [-hl, hl] x [-hw, hw]; fold the centre into the first
  // quadrant by symmetry.
  const Vec2 local = box.frame().to_local(circle.centre);
  const double px = std::abs(local.x), py = std::abs(local.y);
  const double dx = px - box.half_length_m, dy = py - box.half_width_m;
  if (dx > 0.0 || dy > 0.0) {
    // Centre outside: distance to the rectangle, less the radius.
    return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0)) - circle.radius_m;
  }
  // Centre inside: the disc clears by leaving through the nearest side.
  return std::max(dx, dy) - circle.radius_m;
}

bool overlaps(const OrientedBox2& box, const Circle2& circle) noexcept {
  return signed_distance(box, circle) <= 0.0;
}

double distance(const OrientedBox2& box, const Circle2& circle) noexcept {
  return std::max(0.0, signed_distance(box, circle));
}

}  // namespace erm::sim
