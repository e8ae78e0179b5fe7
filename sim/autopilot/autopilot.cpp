#include "sim/autopilot/autopilot.hpp"

#include <algorithm>
#include <cmath>

namespace erm::sim {

namespace {
constexpr double kGravity_mps2 = 9.80665;  // as sim/vehicle/vehicle_model.cpp
constexpr double kAirDensity_kgpm3 = 1.2;  // likewise
}  // namespace

Autopilot::Autopilot(const RoadLoop& road, const VehicleParams& vehicle, Lane lane,
                     double target_speed_mps, AutopilotParams params) noexcept
    : road_(&road), vehicle_(vehicle), lane_(lane), target_speed_mps_(target_speed_mps),
      params_(params) {}

double Autopilot::lookahead_m(double speed_mps, double lane_offset_m, double per_offset) const noexcept {
  const double travel_m = std::clamp(params_.lookahead_gain_s * speed_mps, params_.lookahead_min_m, params_.lookahead_max_m);
  const double recovery_m = std::min(per_offset * std::abs(lane_offset_m), params_.recovery_lookahead_max_m);
  return std::max(travel_m, recovery_m);
}

double Autopilot::steering(const VehicleState& state) const noexcept {
  return pursue(state, lane_, params_.lookahead_per_offset);
}

double Autopilot::steering_towards(const VehicleState& state, Lane goal_lane, double lookahead_per_offset) const noexcept {
  return pursue(state, goal_lane, lookahead_per_offset);
}

double Autopilot::pursue(const VehicleState& state, Lane goal_lane, double lookahead_per_offset) const noexcept {
  // The goal is taken a lookahead ahead in centreline arc length; on a curve the lane's own arc
  // is up to 7 % shorter or longer (1.75 m off a 25 m radius), which only scales the lookahead.
  const double s_m = road_->locate(state.pose.position()).s_m;
  const double offset_m = lookahead_per_offset > 0.0 ? norm(state.pose.position() - road_->lane_pose(s_m, goal_lane).position()) : 0.0;
  const double ahead_m = lookahead_m(state.speed_mps, offset_m, lookahead_per_offset);
  const double goal_s_m = lane_ == Lane::forward ? s_m + ahead_m : s_m - ahead_m;
  const Vec2 goal = state.pose.to_local(road_->lane_pose(goal_s_m, goal_lane).position());
  const double distance_squared = norm_squared(goal);
  if (distance_squared <= 0.0) return 0.0;
  const double curvature_per_m = 2.0 * goal.y / distance_squared;
  const double wheel_angle_rad = std::atan(vehicle_.wheelbase_m * curvature_per_m);
  // ActuatorCommand's steering is negative to the left; the model's angles are left positive.
  return std::clamp(-wheel_angle_rad / vehicle_.max_steer_angle_rad, -1.0, 1.0);
}

double resistance_mps2(const VehicleParams& vehicle, double speed_mps) noexcept {
  // Rolling g c_rr plus drag rho Cd A v^2 / (2 m), as the model computes them.
  const double drag_mps2 =
      kAirDensity_kgpm3 * vehicle.drag_area_m2 * speed_mps * speed_mps / (2.0 * vehicle.mass_kg);
  return kGravity_mps2 * vehicle.rolling_resistance + drag_mps2;
}

double cruise_throttle(const VehicleParams& vehicle, double speed_mps) noexcept {
  return std::clamp(resistance_mps2(vehicle, speed_mps) / vehicle.max_accel_mps2, 0.0, 1.0);
}

hal::ActuatorCommand Autopilot::command(const VehicleState& state, double dt_s) noexcept {
  hal::ActuatorCommand out;
  out.steering = steering(state);

  const double error_mps = target_speed_mps_ - state.speed_mps;
  const double feed_forward_mps2 = target_speed_mps_ > 0.0 ? resistance_mps2(vehicle_, state.speed_mps) : 0.0;
  const double unsaturated_mps2 = feed_forward_mps2 + params_.speed_kp_per_s * error_mps +
                                  params_.speed_ki_per_s2 * speed_integral_m_;
  // Conditional integration: grow the integral only while the demand is within what the car
  // can deliver, or when the error pulls it back from the limit it sits at.
  const bool saturated_high = unsaturated_mps2 >= vehicle_.max_accel_mps2 && error_mps > 0.0;
  const bool saturated_low = unsaturated_mps2 <= -vehicle_.max_brake_decel_mps2 && error_mps < 0.0;
  if (!saturated_high && !saturated_low) {
    const double limit_m = params_.integral_limit_mps2 / params_.speed_ki_per_s2;
    speed_integral_m_ = std::clamp(speed_integral_m_ + error_mps * dt_s, -limit_m, limit_m);
  }

  if (unsaturated_mps2 >= 0.0) {
    out.throttle = std::min(unsaturated_mps2 / vehicle_.max_accel_mps2, 1.0);
  } else {
    out.brake = std::min(-unsaturated_mps2 / vehicle_.max_brake_decel_mps2, 1.0);
  }
  return out;
}

}  // namespace erm::sim
