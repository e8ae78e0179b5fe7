#include "sim/world/town_layout.hpp"

#include <cmath>

#include "sim/geometry/vec.hpp"

namespace erm::sim::town_layout {
namespace {

// Indices of the two straights whose lengths close the loop.
constexpr std::size_t kEastStraight = 0;
constexpr std::size_t kSouthStraight = 10;

// Pieces counter-clockwise round the sketch (sim/world/README.md), starting east from the
// origin. Radii 25-90 m; two right curves (3 and 11) make S-bends, so the loop is not a convex
// ring. The sweeps add up to 360 deg, which closes the heading; the two solved lengths (0 here)
// close the position.
std::vector<PieceSpec> unsolved_pieces() {
  return {
      straight(0.0),       //  0 east: solved (~167 m); location A
      curve(40.0, 90.0),   //  1 left, to north
      straight(60.0),      //  2
      curve(60.0, -60.0),  //  3 right, to north-east (S-bend with 5)
      straight(70.0),      //  4
      curve(90.0, 90.0),   //  5 left, to north-west; location D
      straight(120.0),     //  6 location C
      curve(25.0, 90.0),   //  7 left, the tightest, to south-west
      straight(90.0),      //  8
      curve(60.0, 45.0),   //  9 left, to south-south-west
      straight(0.0),       // 10 solved (~213 m); location B
      curve(50.0, -45.0),  // 11 right, back to south-west
      straight(80.0),      // 12
      curve(35.0, 150.0),  // 13 left, back to east; location E
  };
}

// Where the chain ends when started at the origin heading east (the same construction as
// RoadLoop's: only the end point matters here).
Vec2 end_point(const std::vector<PieceSpec>& pieces) {
  Vec2 position;
  double yaw_rad = 0.0;
  for (const PieceSpec& piece : pieces) {
    if (piece.is_curve()) {
      const double sign = piece.sweep_rad >= 0.0 ? 1.0 : -1.0;
      const Vec2 centre = position + sign * piece.radius_m * perp(unit_at(yaw_rad));
      position = centre - sign * piece.radius_m * perp(unit_at(yaw_rad + piece.sweep_rad));
      yaw_rad += piece.sweep_rad;
    } else {
      position += piece.length_m * unit_at(yaw_rad);
    }
  }
  return position;
}

}  // namespace

std::vector<PieceSpec> loop_pieces() {
  std::vector<PieceSpec> pieces = unsolved_pieces();
  // The end point is affine in the two unknown lengths: gap + a * u + b * v = 0.
  const Vec2 gap = end_point(pieces);
  pieces[kEastStraight].length_m = 1.0;
  const Vec2 u = end_point(pieces) - gap;
  pieces[kEastStraight].length_m = 0.0;
  pieces[kSouthStraight].length_m = 1.0;
  const Vec2 v = end_point(pieces) - gap;
  const double det = cross(u, v);
  pieces[kEastStraight].length_m = cross(v, gap) / det;
  pieces[kSouthStraight].length_m = cross(gap, u) / det;
  return pieces;
}

}  // namespace erm::sim::town_layout
