#include "sim/vehicle/vehicle_params.hpp"

#include <cmath>

namespace erm::sim {
namespace {

bool positive(double v) noexcept { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) noexcept { return std::isfinite(v) && v >= 0.0; }

}  // namespace

VehicleParams with_instant_actuators(VehicleParams p) noexcept {
  p.throttle_lag_s = 0.0;
  p.brake_lag_s = 0.0;
  p.steer_lag_s = 0.0;
  p.max_steer_rate_radps = 20.0;
  return p;
}

const char* validate(const VehicleParams& p) noexcept {
  if (!positive(p.wheelbase_m)) return "wheelbase_m must be finite and > 0";
  if (!positive(p.length_m)) return "length_m must be finite and > 0";
  if (!positive(p.width_m)) return "width_m must be finite and > 0";
  if (!non_negative(p.rear_overhang_m)) return "rear_overhang_m must be finite and >= 0";
  if (p.wheelbase_m + p.rear_overhang_m > p.length_m) {
    return "rear_overhang_m: wheelbase_m + rear_overhang_m must not exceed length_m";
  }
  // Beyond ~57 deg a kinematic bicycle no longer describes a car.
  if (!positive(p.max_steer_angle_rad) || p.max_steer_angle_rad > 1.0) {
    return "max_steer_angle_rad must be in (0, 1] rad";
  }
  if (!positive(p.max_steer_rate_radps)) return "max_steer_rate_radps must be finite and > 0";
  if (!non_negative(p.steer_lag_s)) return "steer_lag_s must be finite and >= 0";
  if (!positive(p.max_accel_mps2)) return "max_accel_mps2 must be finite and > 0";
  // Tyres cannot deliver much more than 1.5 g.
  if (!positive(p.max_brake_decel_mps2) || p.max_brake_decel_mps2 > 15.0) {
    return "max_brake_decel_mps2 must be in (0, 15] m/s^2";
  }
  if (!non_negative(p.throttle_lag_s)) return "throttle_lag_s must be finite and >= 0";
  if (!non_negative(p.brake_lag_s)) return "brake_lag_s must be finite and >= 0";
  if (!non_negative(p.rolling_resistance)) return "rolling_resistance must be finite and >= 0";
  if (!non_negative(p.drag_area_m2)) return "drag_area_m2 must be finite and >= 0";
  if (!positive(p.mass_kg)) return "mass_kg must be finite and > 0";
  if (!positive(p.physics_substep_s) || p.physics_substep_s > kControlPeriod_s) {
    return "physics_substep_s must be in (0, 0.05] s";
  }
  return "";
}

}  // namespace erm::sim
