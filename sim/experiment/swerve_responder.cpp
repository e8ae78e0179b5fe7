#include "sim/experiment/swerve_responder.hpp"

namespace erm::sim {

bo::ResponseStep SwerveResponder::step(double, hal::Action policy_action) noexcept {
  const Lane other = autopilot_->lane() == Lane::forward ? Lane::backward : Lane::forward;
  hal::ActuatorCommand command = hal::to_actuator_command(policy_action);  // the policy's speed
  command.steering = autopilot_->steering_towards(episode_->vehicle(), other);
  return {hal::from_actuator_command(command), base::Status::ok};
}

}  // namespace erm::sim
