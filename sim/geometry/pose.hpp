#pragma once
// A planar pose: position and heading. The local frame has x along the heading (forward) and
// y to the left, so to_world/to_local are a rotation by yaw plus a translation.

#include <cmath>
#include <numbers>

#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from the world x axis

  Vec2 position() const noexcept { return {x_m, y_m}; }
  Vec2 heading() const noexcept { return unit_at(yaw_rad); }

  // A point given in this pose's frame, expressed in the world frame.
  Vec2 to_world(Vec2 local) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x_m + c * local.x - s * local.y, y_m + s * local.x + c * local.y};
  }
  // A world point expressed in this pose's frame (the inverse of to_world).
  Vec2 to_local(Vec2 world) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    const double dx = world.x - x_m, dy = world.y - y_m;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  // Directions rotate but do not translate.
  Vec2 direction_to_world(Vec2 local) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * local.x - s * local.y, s * local.x + c * local.y};
  }
  Vec2 direction_to_local(Vec2 world) const noexcept {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {c * world.x + s * world.y, -s * world.x + c * world.y};
  }
};

// An angle wrapped into (-pi, pi].
inline double wrap_angle(double angle_rad) noexcept {
  constexpr double kPi = std::numbers::pi;
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace erm::sim
