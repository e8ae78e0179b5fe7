#include "sim/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>

namespace erm::sim {
namespace {

constexpr double kGravity_mps2 = 9.80665;
constexpr double kAirDensity_kgpm3 = 1.2;  // sea level, ~20 deg C
// Bounds the loop whatever dt a caller passes; beyond it the substeps get longer.
constexpr int kMaxSubsteps = 1000;

double clamp_or(double value, double lo, double hi, double fallback) noexcept {
  return std::isfinite(value) ? std::clamp(value, lo, hi) : fallback;
}

// The same rules as hal::from_actuator_command, without the round trip through an Action.
hal::ActuatorCommand sanitise(const hal::ActuatorCommand& c) noexcept {
  hal::ActuatorCommand s;
  s.brake = clamp_or(c.brake, 0.0, 1.0, 1.0);
  s.throttle = s.brake > 0.0 ? 0.0 : clamp_or(c.throttle, 0.0, 1.0, 0.0);
  s.steering = clamp_or(c.steering, -1.0, 1.0, 0.0);
  return s;
}

// A first-order lag advanced exactly over h for a held target.
double lag(double value, double target, double tau_s, double h_s) noexcept {
  if (tau_s <= 0.0) return target;
  return target + (value - target) * std::exp(-h_s / tau_s);
}

// sin(x) / x, continuous at 0.
double sinc(double x) noexcept {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

}  // namespace

void VehicleModel::step(VehicleState& state, const hal::ActuatorCommand& command,
                        double dt_s) const noexcept {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return;
  const hal::ActuatorCommand held = sanitise(command);
  // The small allowance keeps 0.05 / 0.005 at 10 substeps despite rounding.
  const double wanted = std::ceil(dt_s / params_.physics_substep_s - 1e-9);
  const int n = static_cast<int>(std::clamp(wanted, 1.0, static_cast<double>(kMaxSubsteps)));
  const double h_s = dt_s / n;
  for (int i = 0; i < n; ++i) substep(state, held, h_s);
}

void VehicleModel::substep(VehicleState& s, const hal::ActuatorCommand& command,
                           double h_s) const noexcept {
  const VehicleParams& p = params_;
  const double resistance_mps2 =
      kGravity_mps2 * p.rolling_resistance +
      0.5 * kAirDensity_kgpm3 * p.drag_area_m2 / p.mass_kg * s.speed_mps * s.speed_mps;
  const auto accel_at = [&](double throttle, double brake) noexcept {
    return p.max_accel_mps2 * throttle - p.max_brake_decel_mps2 * brake - resistance_mps2;
  };

  // Actuators: exact lags; the steering step is clipped to the rate limit, then to the stops.
  const double accel_before = accel_at(s.throttle, s.brake);
  s.throttle = lag(s.throttle, command.throttle, p.throttle_lag_s, h_s);
  s.brake = lag(s.brake, command.brake, p.brake_lag_s, h_s);
  const double accel_mean = 0.5 * (accel_before + accel_at(s.throttle, s.brake));

  const double steer_before = s.steer_angle_rad;
  const double steer_target = -command.steering * p.max_steer_angle_rad;
  const double max_change = p.max_steer_rate_radps * h_s;
  const double change =
      std::clamp(lag(steer_before, steer_target, p.steer_lag_s, h_s) - steer_before, -max_change,
                 max_change);
  s.steer_angle_rad =
      std::clamp(steer_before + change, -p.max_steer_angle_rad, p.max_steer_angle_rad);

  // Speed under the mean acceleration; braking stops the car and never reverses it.
  const double v0 = s.speed_mps;
  double v1 = v0 + accel_mean * h_s;
  double ds_m = 0.5 * (v0 + v1) * h_s;
  if (v1 < 0.0) {
    v1 = 0.0;
    ds_m = v0 > 0.0 ? v0 * v0 / (-2.0 * accel_mean) : 0.0;  // where v reaches 0
  }

  // Position along the arc of the substep's mean curvature: the chord of length
  // ds sinc(dpsi / 2) at the mean heading is exact for a circular arc.
  const double curvature_pm =
      std::tan(0.5 * (steer_before + s.steer_angle_rad)) / p.wheelbase_m;
  const double dpsi_rad = curvature_pm * ds_m;
  const double chord_m = ds_m * sinc(0.5 * dpsi_rad);
  const double chord_heading_rad = s.pose.yaw_rad + 0.5 * dpsi_rad;
  s.pose.x_m += chord_m * std::cos(chord_heading_rad);
  s.pose.y_m += chord_m * std::sin(chord_heading_rad);
  s.pose.yaw_rad = wrap_angle(s.pose.yaw_rad + dpsi_rad);

  s.speed_mps = v1;
  s.accel_mps2 = (v1 - v0) / h_s;
  s.yaw_rate_radps = dpsi_rad / h_s;
  s.odometer_m += ds_m;
}

OrientedBox2 VehicleModel::footprint(const Pose2& rear_axle_pose) const noexcept {
  const Vec2 centre = rear_axle_pose.to_world({0.5 * params_.length_m - params_.rear_overhang_m, 0.0});
  return {centre, 0.5 * params_.length_m, 0.5 * params_.width_m, rear_axle_pose.yaw_rad};
}

}  // namespace erm::sim
