#pragma once
// The two pieces roads are built from, a straight segment and a circular arc, and the query a
// lane keeper and the kerb checks need: where along the piece a point is (arc length s of the
// closest point) and how far to its side (lateral offset, left of the direction of travel
// positive).

#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct PieceProjection {
  double s_m = 0.0;         // arc length from the piece's start to the closest point
  double lateral_m = 0.0;   // signed offset from the supporting line or circle, left positive
  double distance_m = 0.0;  // Euclidean distance to the closest point of the finite piece
  Vec2 closest;             // that point
};
// When the closest point is interior, distance_m == |lateral_m|; beyond an end, s_m is clamped
// to that end while lateral_m still measures from the extended line or circle.

struct Segment2 {
  Vec2 start;
  Vec2 end;

  double length_m() const noexcept;
  Vec2 point_at(double s_m) const noexcept;
  double heading_at(double s_m) const noexcept;  // rad; constant along a segment
};

// Travelled from polar angle start_angle_rad around the centre through sweep_rad: a positive
// sweep runs counter-clockwise (a left-hand curve), a negative one clockwise.
struct Arc2 {
  Vec2 centre;
  double radius_m = 0.0;
  double start_angle_rad = 0.0;
  double sweep_rad = 0.0;

  double length_m() const noexcept;
  Vec2 point_at(double s_m) const noexcept;
  double heading_at(double s_m) const noexcept;  // direction of travel at s, rad
};

PieceProjection project(const Segment2& segment, Vec2 point) noexcept;
PieceProjection project(const Arc2& arc, Vec2 point) noexcept;

}  // namespace erm::sim
