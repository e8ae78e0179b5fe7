#include "hal/types/action.hpp"

#include <algorithm>
#include <cmath>

namespace erm::hal {
namespace {

double clamp_or(double value, double lo, double hi, double fallback) noexcept {
  return std::isfinite(value) ? std::clamp(value, lo, hi) : fallback;
}

}  // namespace

Action sanitize(Action action) noexcept {
  return {clamp_or(action.a1, 0.0, 1.0, kSafeAction.a1), clamp_or(action.a2, 0.0, 1.0, kSafeAction.a2)};
}

ActuatorCommand to_actuator_command(Action action) noexcept {
  const Action a = sanitize(action);
  ActuatorCommand command;
  if (a.a1 < 0.5) {
    command.brake = 1.0 - 2.0 * a.a1;  // 1 at a1 = 0, falling linearly to 0 at a1 = 0.5
  } else {
    command.throttle = 2.0 * a.a1 - 1.0;  // 0 at a1 = 0.5, rising linearly to 1 at a1 = 1
  }
  command.steering = 2.0 * a.a2 - 1.0;
  return command;
}

Action from_actuator_command(ActuatorCommand command) noexcept {
  const double brake = clamp_or(command.brake, 0.0, 1.0, 1.0);
  const double throttle = clamp_or(command.throttle, 0.0, 1.0, 0.0);
  const double steering = clamp_or(command.steering, -1.0, 1.0, 0.0);
  const double a1 = brake > 0.0 ? 0.5 * (1.0 - brake) : 0.5 * (1.0 + throttle);
  return {a1, 0.5 * (steering + 1.0)};
}

}  // namespace erm::hal
