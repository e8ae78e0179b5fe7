#include "sim/plant/vehicle_plant.hpp"

namespace erm::sim {

VehiclePlant::VehiclePlant(ScenarioWorld& world, hal::CanPort& bus, double manual_trigger_distance_m) noexcept
    : world_(world), bus_(bus), manual_trigger_distance_m_(manual_trigger_distance_m) {
  world_.simulator.render(frame_);
}

const hal::Image& VehiclePlant::capture(hal::TimePoint now) noexcept {
  frame_.timestamp = now;
  have_command_this_tick_ = false;
  return frame_;
}

void VehiclePlant::send_messages() noexcept {
  Episode& episode = world_.simulator.episode();
  const auto send = [&](const hal::CanFrame& frame) {
    if (bus_.try_send(frame) != base::Status::ok) ++counters_.send_failed;
  };
  codec::PolicyCommand policy;
  policy.action = world_.autopilot.act(episode.vehicle());
  if (!policy_silent_) send(codec::encode(policy, policy_counter_.next()));
  if (manual_trigger_distance_m_ >= 0.0) {
    codec::TestTrigger trigger;
    trigger.manual_trigger = episode.obstacle_distance().along_lane_m <= manual_trigger_distance_m_;
    send(codec::encode(trigger, trigger_counter_.next()));
  }
  send(codec::encode(vehicle_status(episode.vehicle()), status_counter_.next()));
}

bool VehiclePlant::receive_commands() noexcept {
  hal::CanFrame frame;
  const auto echo = static_cast<std::uint8_t>(frame_.sequence & 0xFFU);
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
    ++counters_.actuator_accepted;
    if (lockstep_ && command.frame_echo != echo) {
      ++counters_.actuator_stale;
      continue;
    }
    newest_ = command;  // latest wins
    newest_received_ = frame.receive_time;
    have_newest_ = true;
    have_command_this_tick_ = true;
  }
  return have_command_this_tick_;
}

StepResult VehiclePlant::advance(hal::TimePoint now) noexcept {
  const bool fresh = receive_commands();
  const bool usable = lockstep_ ? fresh : have_newest_ && now - newest_received_ <= kCommandHold;
  if (usable) {
    applied_ = newest_;
    if (!fresh) ++counters_.actuator_held;
  } else {
    ++counters_.actuator_missing;
    applied_ = codec::ActuatorCommand{};  // the actuators' safe state: full brake, straight
  }
  // The episode records who drove (the responder's ticks mark the trigger).
  const Driver driver = applied_.supervisor_state == codec::kSupervisorResponding ? Driver::responder : Driver::policy;
  return world_.simulator.step(applied_.action, driver, frame_);
}

}  // namespace erm::sim
