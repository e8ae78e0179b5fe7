#pragma once
// Kinematic bicycle model of a passenger car with first-order actuator lags (Rajamani, "Vehicle
// Dynamics and Control", ch. 2, with the rear axle as reference point; see vehicle_state.hpp):
//
//   x' = v cos(psi),  y' = v sin(psi),  psi' = v tan(delta) / L,
//   v' = a_max u_t - a_brake u_b - g c_rr - (rho Cd A / 2m) v^2   while v > 0 (v never < 0),
//   u_t' = (throttle - u_t) / tau_t,  u_b' = (brake - u_b) / tau_b,
//   delta' = clamp((delta_cmd - delta) / tau_s, -rate_max, rate_max),  |delta| <= delta_max,
//
// with delta_cmd = -steering * delta_max (the command's negative = left; the model's angles are
// counter-clockwise positive). Each substep advances the lags exactly for a held command (the
// steering lag's step is then clipped to the rate limit), the speed with the mean of the
// acceleration at both ends (stopping exactly where v reaches 0 under it), and the position
// along the exact circular arc of the mean curvature. Deterministic: no state besides the
// VehicleState, no randomness.

#include "hal/types/action.hpp"
#include "sim/geometry/oriented_box.hpp"
#include "sim/vehicle/vehicle_params.hpp"
#include "sim/vehicle/vehicle_state.hpp"

namespace erm::sim {

class VehicleModel {
 public:
  // Precondition: validate(params) is "" (the simulator checks it when loading its configuration).
  explicit VehicleModel(const VehicleParams& params) noexcept : params_(params) {}

  const VehicleParams& params() const noexcept { return params_; }

  // Advances state by dt_s (one control tick by default) holding the command. The command is
  // sanitised as the HAL does (clamped; non-finite brake -> full brake, throttle -> 0, steering
  // -> straight; brake wins over throttle). A non-finite or non-positive dt_s changes nothing.
  void step(VehicleState& state, const hal::ActuatorCommand& command,
            double dt_s = kControlPeriod_s) const noexcept;

  // The body outline for collision checks: length x width, its centre
  // (length / 2 - rear_overhang) ahead of the rear axle.
  OrientedBox2 footprint(const Pose2& rear_axle_pose) const noexcept;

 private:
  void substep(VehicleState& state, const hal::ActuatorCommand& command, double h_s) const noexcept;

  VehicleParams params_;
};

}  // namespace erm::sim
