#pragma once
// When the detector may fire: once its window holds steady driving (issue 17; METHOD.md section
// 5 leaves "re-arm the detector" to the implementation).
//
// The quadratic extrapolation assumes the error of nominal driving: a smooth function of time
// as the view slides by. A window that spans a take-over (the start-up failsafe, a response) or
// a speed transient (pulling away after a stop) holds views the policy's steady driving never
// shows, and its fit can cross ULe on them alone. That was the first campaign's loop of false
// alarms: a response stops the car, the policy pulls away, the detector fires again, ...
//
// The rule: a tick is steady when the policy drives (monitoring), the vehicle's speed is known
// (VehicleStatus, fresh) and at least min_speed_mps. The detector is armed when the last M ticks
// (its window) were all steady and their speeds spread (max - min) by at most
// max_speed_spread_mps. With M = 15 (0.75 s) and 0.5 m/s that is an average acceleration below
// about 0.7 m/s^2: cruising, or the end of pulling away; the autopilot's pull-away from a stop
// to 20 km/h (about 2 m/s^2) and a full brake (8 m/s^2) are not steady.
// require_steady = false restores the first campaign's rule: armed whenever the window is full.
//
// Bounded work, no heap: a fixed ring of the last M speeds.

#include <cstddef>

#include "algorithms/detection/emergency_detector.hpp"
#include "hal/base/ring_buffer.hpp"

namespace erm::executive {

struct ArmingConfig {
  bool require_steady = true;
  double min_speed_mps = 1.0;
  double max_speed_spread_mps = 0.5;
};

// "" if valid, else one line naming the field.
const char* validate(const ArmingConfig& config) noexcept;

class DetectorArming {
 public:
  static constexpr std::size_t kMaxWindow = detection::EmergencyDetector::kMaxWindow;

  // window_ticks = the detector's M (1..kMaxWindow). Clears the history.
  void configure(const ArmingConfig& config, std::size_t window_ticks) noexcept;

  // One tick. policy_drives: the supervisor is monitoring; speed_mps: the vehicle's speed, or
  // NaN when it is unknown or stale. Returns armed().
  bool observe(bool policy_drives, double speed_mps) noexcept;
  bool armed() const noexcept { return armed_; }
  void reset() noexcept;

 private:
  ArmingConfig config_{};
  std::size_t window_ticks_ = 15;
  base::RingBuffer<double, kMaxWindow> speeds_;  // the steady run's newest speeds
  bool armed_ = false;
};

}  // namespace erm::executive
