#pragma once
// The state of the simulated car. The reference point is the centre of the rear axle: in the
// kinematic bicycle model the velocity there points along the heading (no side-slip angle), so
// the pose's yaw is also the direction of travel, the yaw rate is v tan(delta) / L and the turn
// radius of the reference point is exactly L / tan(delta). Pure pursuit, the autopilot's lane
// keeper, is stated for the rear axle too.

#include "hal/types/vehicle_status.hpp"
#include "sim/geometry/pose.hpp"

namespace erm::sim {

struct VehicleState {
  Pose2 pose;                    // rear-axle centre and heading, world frame
  double speed_mps = 0.0;        // along the heading, never negative (the car does not reverse)
  double steer_angle_rad = 0.0;  // delivered road-wheel angle (lagged), left positive
  double accel_mps2 = 0.0;       // mean longitudinal acceleration over the last substep
  double yaw_rate_radps = 0.0;   // mean over the last substep
  double throttle = 0.0;         // delivered throttle fraction in [0, 1] (lagged)
  double brake = 0.0;            // delivered brake fraction in [0, 1] (lagged)
  double odometer_m = 0.0;       // path length driven
};

// What the car's own sensors report of this state (CAN message VehicleStatus).
inline hal::VehicleStatus vehicle_status(const VehicleState& state) noexcept {
  return {state.speed_mps, state.yaw_rate_radps, state.steer_angle_rad};
}

}  // namespace erm::sim
