#pragma once
// The paper's "worst-case agent": it keeps its lane and holds its set speed, and never avoids
// anything (issue 4). Two independent loops:
//
// - Lane keeping by pure pursuit (Coulter, "Implementation of the Pure Pursuit Path Tracking
//   Algorithm", CMU-RI-TR-92-01) at the rear axle, the reference point of the bicycle model: the
//   goal point is the lane centre a lookahead distance ahead along the road, and the wheel angle
//   is the one whose circle through the rear axle reaches it, delta = atan(2 L y / l^2) with y the
//   goal's lateral offset in the car's frame and l its distance.
// - Speed by a PI controller on the speed error with a feed-forward of the rolling and air
//   resistance, producing an acceleration demand that becomes a throttle or a brake fraction,
//   never both. Anti-windup by conditional integration: the integral stops growing while the
//   demand is saturated in the direction of the error.
//
// The road is a junction-free loop, so the "random route choice" of the paper is the lane (the
// direction of travel) the caller picks; the autopilot follows whichever Lane it is given.

#include "hal/types/action.hpp"
#include "sim/vehicle/vehicle_params.hpp"
#include "sim/vehicle/vehicle_state.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

struct AutopilotParams {
  // Lookahead l = clamp(gain * v, min, max). 0.5 s of travel is 2.8 m at 20 km/h and 4.2 m at
  // 30 km/h: short enough that the pursuit barely cuts the 25 m curves (the corner-cutting of pure
  // pursuit grows like l^2 / R), long enough to damp the steering lag and rate limit.
  double lookahead_gain_s = 0.5;
  double lookahead_min_m = 2.5;
  double lookahead_max_m = 8.0;
  // Far from the lane (after a lane change or an avoidance someone else steered) the goal is at
  // least this many lateral offsets ahead, up to recovery_lookahead_max_m: the return then
  // approaches the lane at about 11 degrees instead of at full lock, and the steering lag and
  // rate limit cannot make it overshoot across the road (without it a 1.5 m offset at 20 km/h
  // ended 4.7 m past the lane, over the kerb: tests/unit/test_episode.cpp). Within 0.5 m of the
  // lane (all nominal driving stays within 0.3 m) the speed term above is the larger one, so
  // lane keeping and the nominal dataset are unchanged.
  double lookahead_per_offset = 5.0;
  double recovery_lookahead_max_m = 20.0;
  // PI on the speed error, as an acceleration demand: 1 m/s^2 per m/s settles a step within a
  // couple of seconds against the 0.3 s powertrain lag without overshoot worth mentioning; the
  // integral only trims what the resistance feed-forward gets wrong.
  double speed_kp_per_s = 1.0;
  double speed_ki_per_s2 = 0.2;
  // The integral's share of the demand is held within +-1 m/s^2 (a slope of about 10 %).
  double integral_limit_mps2 = 1.0;
};

// The model's resistive deceleration at a speed (rolling plus air; vehicle_model.hpp).
double resistance_mps2(const VehicleParams& vehicle, double speed_mps) noexcept;
// The throttle fraction that cancels it: what a car cruising at that speed holds (episodes start
// the car in that state).
double cruise_throttle(const VehicleParams& vehicle, double speed_mps) noexcept;

class Autopilot {
 public:
  // Precondition: validate(vehicle) is "" and target_speed_mps >= 0.
  Autopilot(const RoadLoop& road, const VehicleParams& vehicle, Lane lane, double target_speed_mps,
            AutopilotParams params = {}) noexcept;

  // One control tick: steering from the lane, throttle or brake from the speed error. dt_s is
  // the tick the integral advances by.
  hal::ActuatorCommand command(const VehicleState& state,
                               double dt_s = kControlPeriod_s) noexcept;
  // The same command in the paper's action space (Table D1), as a policy would output it.
  hal::Action act(const VehicleState& state, double dt_s = kControlPeriod_s) noexcept {
    return hal::from_actuator_command(command(state, dt_s));
  }

  // The pursuit's lookahead at a speed: the travel lookahead, or `per_offset` times the distance
  // from the goal lane's centre if that is longer (up to recovery_lookahead_max_m).
  double lookahead_m(double speed_mps, double lane_offset_m = 0.0, double per_offset = 0.0) const noexcept;
  // Pure pursuit alone: the steering fraction in [-1, 1] (negative = left, as ActuatorCommand),
  // with the recovery lookahead when far from its lane.
  double steering(const VehicleState& state) const noexcept;
  // Towards the centre of `goal_lane` while travelling in this autopilot's direction: with the
  // other lane, a lane change (the swerve heuristic of the experiments). The lookahead is at
  // least `lookahead_per_offset` lateral offsets (0: the travel lookahead alone).
  double steering_towards(const VehicleState& state, Lane goal_lane, double lookahead_per_offset = 0.0) const noexcept;

  Lane lane() const noexcept { return lane_; }
  double target_speed_mps() const noexcept { return target_speed_mps_; }
  void reset() noexcept { speed_integral_m_ = 0.0; }

 private:
  double pursue(const VehicleState& state, Lane goal_lane, double lookahead_per_offset) const noexcept;

  const RoadLoop* road_;
  VehicleParams vehicle_;
  Lane lane_;
  double target_speed_mps_;
  AutopilotParams params_;
  double speed_integral_m_ = 0.0;  // integral of the speed error
};

}  // namespace erm::sim
