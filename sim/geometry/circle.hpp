#pragma once
// A circle in the ground plane: the footprint of poles and tree trunks.

#include "sim/geometry/oriented_box.hpp"
#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct Circle2 {
  Vec2 centre;
  double radius_m = 0.0;
};

// Touching counts as overlap.
bool overlaps(const OrientedBox2& box, const Circle2& circle) noexcept;

// Gap between the rectangle and the disc when apart; when they overlap, minus the penetration
// depth (how far the disc must move to clear the rectangle).
double signed_distance(const OrientedBox2& box, const Circle2& circle) noexcept;

// The clearance: signed_distance clamped at 0.
double distance(const OrientedBox2& box, const Circle2& circle) noexcept;

}  // namespace erm::sim
