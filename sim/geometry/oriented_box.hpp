#pragma once
// An oriented rectangle in the ground plane: vehicle footprints, obstacles, building walls.
// Collision is the separating-axis test; clearance is the exact Euclidean gap between the two
// rectangles, which is what "minimum clearance to the obstacle" reports.

#include <array>

#include "sim/geometry/pose.hpp"
#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct OrientedBox2 {
  Vec2 centre;
  double half_length_m = 0.0;  // along the box's own x axis (its heading)
  double half_width_m = 0.0;   // along its y axis
  double yaw_rad = 0.0;

  Pose2 frame() const noexcept { return {centre.x, centre.y, yaw_rad}; }
  // Counter-clockwise from the front-left corner: front-left, rear-left, rear-right, front-right.
  std::array<Vec2, 4> corners() const noexcept;
  // Points on the boundary count as inside.
  bool contains(Vec2 point) const noexcept;
};

// True when the closed rectangles share at least one point (touching counts as overlap).
bool overlaps(const OrientedBox2& a, const OrientedBox2& b) noexcept;

// Euclidean gap between the two rectangles when apart; when they overlap, minus the penetration
// depth (the shortest translation that separates them, along one of the four edge normals).
double signed_distance(const OrientedBox2& a, const OrientedBox2& b) noexcept;

// The clearance: signed_distance clamped at 0 (0 whenever they touch or overlap).
double distance(const OrientedBox2& a, const OrientedBox2& b) noexcept;

// Euclidean distance from a point to the rectangle (0 inside).
double distance(const OrientedBox2& box, Vec2 point) noexcept;

}  // namespace erm::sim
