#pragma once
// The action space of the paper (METHOD.md section 6, Table D1): a = [a1, a2], each in [0, 1].
//   a1 longitudinal: 0 full brake ... 0.5 coast ... 1 full throttle (linear on each side)
//   a2 steering:     0 full left  ... 0.5 straight ... 1 full right (proportional)
// and its conversion to the actuator fractions the vehicle understands.

namespace erm::hal {

struct Action {
  double a1 = 0.5;
  double a2 = 0.5;
};

// Actuator fractions: throttle and brake in [0, 1] (never both non-zero),
// steering in [-1, 1] of the maximum road-wheel angle, negative = left.
struct ActuatorCommand {
  double throttle = 0.0;
  double brake = 0.0;
  double steering = 0.0;
};

inline constexpr Action kNeutralAction{0.5, 0.5};
inline constexpr Action kSafeAction{0.0, 0.5};  // full brake, wheels straight

// Clamps each component to [0, 1]. A non-finite component is replaced by its safe value
// (a1 -> 0 full brake, a2 -> 0.5 straight): a corrupted command must never steer or accelerate.
Action sanitize(Action action) noexcept;

ActuatorCommand to_actuator_command(Action action) noexcept;  // sanitizes first

// Inverse of to_actuator_command on its image. Inputs are sanitised the same way (non-finite ->
// brake 1, steering 0); if both throttle and brake are set, brake wins.
Action from_actuator_command(ActuatorCommand command) noexcept;

}  // namespace erm::hal
