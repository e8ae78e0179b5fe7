#pragma once
// Parameters of the simulated passenger car: a mid-size sedan (the class of the paper's CARLA
// ego vehicles). Dimension terms follow ISO 612 (wheelbase, overhang, overall length and width);
// axes and signs follow ISO 8855 / SAE J670 (x forward, y left, yaw and steering angle positive
// counter-clockwise, i.e. to the left). The bicycle model itself is the kinematic one of
// Rajamani, "Vehicle Dynamics and Control", chapter 2. Values below are typical values for the
// class, not the data of one car; where a figure is derived, the comment shows how.

#include "hal/types/time.hpp"

namespace erm::sim {

// The control rate of the whole system (hal::kTickPeriod, 20 Hz): one VehicleModel::step per tick.
inline constexpr double kControlPeriod_s = hal::to_seconds(hal::kTickPeriod);

struct VehicleParams {
  // --- Geometry ---------------------------------------------------------------------------
  // Typical value: current mid-size sedans list 2.7-2.9 m in manufacturers' data.
  double wheelbase_m = 2.80;
  // Typical overall length and width (body, without mirrors) of the class: ~4.7-4.9 m, ~1.85 m.
  double length_m = 4.70;
  double width_m = 1.85;
  // Rear axle to rear bumper. Typical value ~1.0 m; it leaves a 0.9 m front overhang here.
  double rear_overhang_m = 1.00;

  // --- Steering (road-wheel angle of the bicycle model's single front wheel) -------------
  // Derived from a typical kerb-to-kerb turning circle of ~11.5-11.8 m for the class: with
  // L = 2.8 m and 33 deg the rear-axle radius L / tan(33 deg) = 4.31 m gives an outer front
  // wheel radius of about sqrt((4.31 + 0.8)^2 + 2.8^2) = 5.8 m (0.8 m = half the track).
  double max_steer_angle_rad = 0.5760;  // 33 deg
  // Typical value: a fast human or EPS steering input of ~500 deg/s at the hand wheel through a
  // typical 14-16:1 steering ratio, i.e. ~34 deg/s at the road wheel.
  double max_steer_rate_radps = 0.60;
  // First-order lag of the steering actuator (EPS motor and linkage). Typical value.
  double steer_lag_s = 0.10;

  // --- Longitudinal -----------------------------------------------------------------------
  // Typical value: 0-100 km/h in ~9 s for the class is a mean of ~3.1 m/s^2; at the 20-30 km/h
  // of the scenarios the car is traction- rather than power-limited, so it is held constant.
  double max_accel_mps2 = 3.0;
  // Full (ABS) braking on dry asphalt: tyre-road friction ~0.8-0.9 gives ~7-9 m/s^2; 8 is the
  // middle of that range. (UN Regulation 13-H asks at least about 6.4 m/s^2 of passenger cars;
  // magazine tests of modern cars on good tyres report 9-10, so 8 is a typical, not best, car.)
  double max_brake_decel_mps2 = 8.0;
  // First-order lags from command to delivered acceleration. Typical values: brake pressure
  // builds up in a few tenths of a second (tau = 0.2 s reaches 86 % at 0.4 s); the powertrain
  // answers more slowly than the brakes.
  double throttle_lag_s = 0.30;
  double brake_lag_s = 0.20;

  // --- Resistances (set both to 0 for the ideal model of the analytic tests) --------------
  // Typical rolling-resistance coefficient of passenger-car tyres on asphalt: 0.010-0.015.
  double rolling_resistance = 0.012;
  // Drag area Cd * A: typical Cd ~0.28 times frontal area ~2.3 m^2.
  double drag_area_m2 = 0.65;
  // Typical kerb mass of the class plus a driver (only divides the aerodynamic force).
  double mass_kg = 1600.0;

  // --- Integration ------------------------------------------------------------------------
  // Physics substep: 10 per control tick. step() splits its dt into
  // ceil(dt / physics_substep_s) equal substeps.
  double physics_substep_s = 0.005;
};

// The plant of a sensitivity study (erm-sim experiment --actuators instant), not a car: `p` with
// actuators that answer within one physics substep: no throttle, brake or steering lag, and a
// steering rate of 20 rad/s, lock to lock in 58 ms (about one 50 ms tick). It bounds how much
// of the method's trouble comes from actuators slower than its one-tick credit (METHOD.md
// section 5 credits each action with the next tick's error-rate).
VehicleParams with_instant_actuators(VehicleParams p) noexcept;

// "" when the parameters are usable, otherwise a one-line message naming the first bad field.
const char* validate(const VehicleParams& params) noexcept;

}  // namespace erm::sim
