#include "sim/geometry/road_piece.hpp"

#include <cmath>
#include <numbers>

#include "sim/geometry/segment.hpp"

namespace erm::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double sweep_sign(const Arc2& arc) noexcept { return arc.sweep_rad >= 0.0 ? 1.0 : -1.0; }

}  // namespace

double Segment2::length_m() const noexcept { return norm(end - start); }

Vec2 Segment2::point_at(double s_m) const noexcept {
  return start + s_m * normalised(end - start);
}

double Segment2::heading_at(double) const noexcept {
  const Vec2 d = end - start;
  return std::atan2(d.y, d.x);
}

double Arc2::length_m() const noexcept { return radius_m * std::abs(sweep_rad); }

Vec2 Arc2::point_at(double s_m) const noexcept {
  return centre + radius_m * unit_at(start_angle_rad + sweep_sign(*this) * s_m / radius_m);
}

double Arc2::heading_at(double s_m) const noexcept {
  // The tangent is the radius direction turned a quarter towards the direction of travel.
  const double sign = sweep_sign(*this);
  return start_angle_rad + sign * (s_m / radius_m + 0.5 * std::numbers::pi);
}

PieceProjection project(const Segment2& segment, Vec2 point) noexcept {
  const double u = closest_parameter(segment.start, segment.end, point);
  const Vec2 closest = segment.start + u * (segment.end - segment.start);
  const Vec2 direction = normalised(segment.end - segment.start);
  return {u * segment.length_m(), cross(direction, point - segment.start), norm(point - closest),
          closest};
}

PieceProjection project(const Arc2& arc, Vec2 point) noexcept {
  const double sign = sweep_sign(arc);
  const Vec2 offset = point - arc.centre;
  const double r = norm(offset);
  // The centre of a counter-clockwise arc lies on the left of travel: inside is left.
  const double lateral = sign * (arc.radius_m - r);

  // Angle travelled from the start to the point's polar angle, in [0, 2 pi).
  double travelled = sign * (std::atan2(offset.y, offset.x) - arc.start_angle_rad);
  travelled = std::fmod(travelled, kTwoPi);
  if (travelled < 0.0) travelled += kTwoPi;

  const double sweep = std::abs(arc.sweep_rad);
  if (travelled <= sweep) {
    const Vec2 closest = arc.point_at(arc.radius_m * travelled);
    return {arc.radius_m * travelled, lateral, std::abs(r - arc.radius_m), closest};
  }
  // Outside the swept angle the closest point of the arc is one of its ends.
  const Vec2 first = arc.point_at(0.0), last = arc.point_at(arc.length_m());
  const double to_first = norm(point - first), to_last = norm(point - last);
  if (to_first <= to_last) return {0.0, lateral, to_first, first};
  return {arc.length_m(), lateral, to_last, last};
}

}  // namespace erm::sim
