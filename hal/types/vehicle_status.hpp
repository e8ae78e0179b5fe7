#pragma once
// What the vehicle reports about its own motion each tick (CAN message VehicleStatus, 0x130):
// the firmware uses the speed to judge whether the car is driving steadily (the detector's
// arming rule, runtime/executive/detector_arming.hpp); yaw rate and steering angle are for
// telemetry and plausibility.

namespace erm::hal {

struct VehicleStatus {
  double speed_mps = 0.0;           // >= 0, over ground
  double yaw_rate_radps = 0.0;      // counter-clockwise (left) positive
  double steering_angle_rad = 0.0;  // road-wheel angle, left positive
};

}  // namespace erm::hal
