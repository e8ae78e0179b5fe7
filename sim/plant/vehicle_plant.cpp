#include "sim/plant/vehicle_plant.hpp"

namespace erm::sim {

VehiclePlant::VehiclePlant(ScenarioWorld& world, hal::CanPort& bus, double manual_trigger_distance_m) noexcept
    : world_(world), bus_(bus), manual_trigger_distance_m_(manual_trigger_distance_m) {
  world_.simulator.render(frame_);
}

void VehiclePlant::publish(hal::TimePoint now) noexcept {
  frame_.timestamp = now;
  Episode& episode = world_.simulator.episode();
  codec::PolicyCommand policy;
  policy.action = world_.autopilot.act(episode.vehicle());
  if (bus_.try_send(codec::encode(policy, policy_counter_.next())) != base::Status::ok) ++counters_.send_failed;
  if (bus_.try_send(codec::encode(vehicle_status(episode.vehicle()), status_counter_.next())) != base::Status::ok)
    ++counters_.send_failed;
  if (manual_trigger_distance_m_ >= 0.0) {
    codec::TestTrigger trigger;
    trigger.manual_trigger = episode.obstacle_distance().along_lane_m <= manual_trigger_distance_m_;
    if (bus_.try_send(codec::encode(trigger, trigger_counter_.next())) != base::Status::ok) ++counters_.send_failed;
  }
}

StepResult VehiclePlant::advance() noexcept {
  bool have_command = false;
  hal::CanFrame frame;
  // Bounded: the bus queue holds at most its capacity; other nodes' frames are not ours.
  while (bus_.try_receive(frame) == base::Status::ok) {
    if (frame.extended_id || frame.id != codec::kActuatorCommandId) continue;
    codec::ActuatorCommand command;
    std::uint8_t counter = 0;
    if (codec::decode(frame, command, counter) != base::Status::ok ||
        !codec::accepted(actuator_sequence_.check(counter))) {
      ++counters_.actuator_rejected;
      continue;
    }
    applied_ = command;  // latest wins
    have_command = true;
    ++counters_.actuator_accepted;
  }
  if (!have_command) {
    ++counters_.actuator_missing;
    applied_ = codec::ActuatorCommand{};  // the actuators' safe state: full brake, straight
  }
  // The episode records who drove (the responder's ticks mark the trigger).
  const Driver driver = applied_.supervisor_state == codec::kSupervisorResponding ? Driver::responder : Driver::policy;
  return world_.simulator.step(applied_.action, driver, frame_);
}

}  // namespace erm::sim
