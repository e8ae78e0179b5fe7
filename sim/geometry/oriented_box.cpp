#include "sim/geometry/oriented_box.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/geometry/segment.hpp"

namespace erm::sim {
namespace {

// Half the extent of box b projected on the unit axis n.
double projected_radius(const OrientedBox2& b, Vec2 n) noexcept {
  const Vec2 ux = unit_at(b.yaw_rad);
  const Vec2 uy = perp(ux);
  return b.half_length_m * std::abs(dot(ux, n)) + b.half_width_m * std::abs(dot(uy, n));
}

// Separation of the two boxes' projections on the unit axis n: positive = a gap of that size,
// negative = overlap of that size.
double axis_separation(const OrientedBox2& a, const OrientedBox2& b, Vec2 n) noexcept {
  return std::abs(dot(b.centre - a.centre, n)) - projected_radius(a, n) - projected_radius(b, n);
}

// The largest separation over the four candidate axes (each box's edge normals). For two convex
// polygons it is > 0 exactly when they are disjoint, and when they overlap its magnitude is the
// penetration depth (the minimum translation is along an edge normal).
double max_axis_separation(const OrientedBox2& a, const OrientedBox2& b) noexcept {
  const Vec2 axes[4] = {unit_at(a.yaw_rad), perp(unit_at(a.yaw_rad)), unit_at(b.yaw_rad),
                        perp(unit_at(b.yaw_rad))};
  double best = axis_separation(a, b, axes[0]);
  for (int i = 1; i < 4; ++i) best = std::max(best, axis_separation(a, b, axes[i]));
  return best;
}

// Smallest distance from a corner of `from` to an edge of `to`.
double corner_to_edge_distance(const OrientedBox2& from, const OrientedBox2& to) noexcept {
  const auto p = from.corners();
  const auto q = to.corners();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, point_segment_distance(q[j], q[(j + 1) % 4], p[i]));
    }
  }
  return best;
}

}  // namespace

std::array<Vec2, 4> OrientedBox2::corners() const noexcept {
  const Pose2 f = frame();
  return {f.to_world({half_length_m, half_width_m}), f.to_world({-half_length_m, half_width_m}),
          f.to_world({-half_length_m, -half_width_m}), f.to_world({half_length_m, -half_width_m})};
}

bool OrientedBox2::contains(Vec2 point) const noexcept {
  const Vec2 p = frame().to_local(point);
  return std::abs(p.x) <= half_length_m && std::abs(p.y) <= half_width_m;
}

bool overlaps(const OrientedBox2& a, const OrientedBox2& b) noexcept {
  return max_axis_separation(a, b) <= 0.0;
}

double signed_distance(const OrientedBox2& a, const OrientedBox2& b) noexcept {
  const double separation = max_axis_separation(a, b);
  if (separation <= 0.0) return separation;
  // Disjoint convex polygons: the closest pair always involves a corner of one and an edge of
  // the other, so 2 x 16 corner-edge distances give the exact gap (the axis separation is only
  // a lower bound when the closest features are two corners).
  return std::min(corner_to_edge_distance(a, b), corner_to_edge_distance(b, a));
}

double distance(const OrientedBox2& a, const OrientedBox2& b) noexcept {
  return std::max(0.0, signed_distance(a, b));
}

double distance(const OrientedBox2& box, Vec2 point) noexcept {
  const Vec2 p = box.frame().to_local(point);
  const double dx = std::max(0.0, std::abs(p.x) - box.half_length_m);
  const double dy = std::max(0.0, std::abs(p.y) - box.half_width_m);
  return std::hypot(dx, dy);
}

}  // namespace erm::sim
