#pragma once
// How a road loop is described: a list of straights and circular curves, each starting where
// the previous one ends and in its direction, so consecutive pieces join tangentially by
// construction (the layout never states a position or heading of its own).

#include <numbers>

namespace erm::sim {

struct PieceSpec {
  double length_m = 0.0;   // straights only; a curve's length is radius * |sweep|
  double radius_m = 0.0;   // 0 for a straight
  double sweep_rad = 0.0;  // curves only: positive turns left (counter-clockwise)

  bool is_curve() const noexcept { return radius_m > 0.0; }
};

constexpr PieceSpec straight(double length_m) noexcept { return {length_m, 0.0, 0.0}; }
constexpr PieceSpec curve(double radius_m, double sweep_deg) noexcept {
  return {0.0, radius_m, sweep_deg * std::numbers::pi / 180.0};
}

}  // namespace erm::sim
