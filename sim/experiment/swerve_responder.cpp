#include "sim/experiment/swerve_responder.hpp"

#include <cmath>

namespace erm::sim {

// The pursuit's goal at least two lateral offsets ahead: the car heads into the other lane at
// up to ~27 degrees. With the travel lookahead alone (2.8 m at 20 km/h against a 3.5 m
// offset) the swerve went to full lock and over the far kerb into the street furniture
// (Test 1, 5 replications per scenario: 4.4 % success against 37.8 % with this).
constexpr double kSwerveLookaheadPerOffset = 2.0;

bo::ResponseStep SwerveResponder::step(double error, hal::Action policy_action) noexcept {
  if (!std::isfinite(error)) return bo::kNotFiniteStep;  // unused, yet refused as by every responder
  const Lane other = autopilot_->lane() == Lane::forward ? Lane::backward : Lane::forward;
  hal::ActuatorCommand command = hal::to_actuator_command(policy_action);  // the policy's speed
  command.steering = autopilot_->steering_towards(episode_->vehicle(), other, kSwerveLookaheadPerOffset);
  return {hal::from_actuator_command(command), base::Status::ok};
}

}  // namespace erm::sim
