#pragma once
// The simulated vehicle as the firmware sees it over CAN: the policy ECU (the autopilot, the
// trained policy's stand-in) sends its command, the test bench sends the manual trigger, the
// vehicle's sensors send its motion (VehicleStatus), the camera publishes its frame, and the
// actuators take the firmware's actuator command, each message checked as a real actuator
// gateway would (ID, length, CRC, alive counter).
//
// One tick of the plant, around the firmware's tick at the same instant:
//   capture(now)      the frame of the current state, stamped `now`, for the caller's camera
//                     channel (published before the messages: see below)
//   send_messages()   the policy command, the test trigger, then the vehicle status -- last, so
//                     that in lockstep it closes the tick's messages (runtime/ecu/lockstep.hpp)
//   advance(now)      takes the actuator commands that arrived and drives the next 50 ms of
//                     physics with the newest accepted one; renders the new state's frame
//
// The actuators' own rule (as a gateway that must never be bypassed silently):
// - In real time: the newest accepted command is applied while it is at most kCommandHold
//   (150 ms, three periods) old by its receive time; after that the actuators apply their safe
//   state (full brake, wheels straight) and count it. In-process every tick brings its command.
// - In lockstep (set_lockstep): only the command that echoes the frame published this tick
//   (ActuatorCommand::frame_echo) drives the tick; one answering an older frame is counted stale
//   and ignored, and with none the safe state is applied. Time is the simulation's, so receive
//   times (a socket's, on the host's clock) do not enter.
// No heap and no exceptions per tick; the bus and the simulator are the caller's.

#include <chrono>
#include <cstdint>

#include "hal/ports/can_port.hpp"
#include "hal/types/image.hpp"
#include "runtime/codec/alive_counter.hpp"
#include "runtime/codec/messages.hpp"
#include "sim/plant/scenario_world.hpp"

namespace erm::sim {

struct PlantCounters {
  std::uint64_t actuator_accepted = 0;
  std::uint64_t actuator_rejected = 0;  // format, CRC or alive counter
  std::uint64_t actuator_stale = 0;     // lockstep: valid, but answering another frame
  std::uint64_t actuator_held = 0;      // real time: ticks that re-applied an earlier tick's command
  std::uint64_t actuator_missing = 0;   // ticks without a usable command: safe state applied
  std::uint64_t send_failed = 0;        // policy, status or trigger frames the bus refused
};

class VehiclePlant {
 public:
  static constexpr hal::Duration kCommandHold = std::chrono::milliseconds(150);

  // manual_trigger_distance_m: the test bench raises the trigger once the obstacle is this
  // close along the lane (Test 2); negative: no test bench on the bus.
  VehiclePlant(ScenarioWorld& world, hal::CanPort& bus, double manual_trigger_distance_m = -1.0) noexcept;

  void set_lockstep(bool lockstep) noexcept { lockstep_ = lockstep; }
  // Fault injection (HIL): while silent the policy ECU sends nothing; the rest goes on.
  void set_policy_silent(bool silent) noexcept { policy_silent_ = silent; }

  // Stamps the current state's frame (rendered by the constructor or the last advance) `now`.
  const hal::Image& capture(hal::TimePoint now) noexcept;
  void send_messages() noexcept;
  // Takes the actuator commands that arrived (bounded by the port's queue). True when the
  // command for this tick is in: in lockstep the one echoing the captured frame; in real time
  // any accepted command received since the last capture.
  bool receive_commands() noexcept;
  // receive_commands(), then applies the command by the rule above for one tick and renders
  // the new state's frame. Returns the step's events.
  StepResult advance(hal::TimePoint now) noexcept;

  const hal::Image& frame() const noexcept { return frame_; }
  const codec::ActuatorCommand& applied() const noexcept { return applied_; }  // the last tick's
  const PlantCounters& counters() const noexcept { return counters_; }
  bool done() const noexcept { return world_.simulator.episode().done(); }

 private:
  ScenarioWorld& world_;
  hal::CanPort& bus_;
  double manual_trigger_distance_m_;
  bool lockstep_ = false;
  bool policy_silent_ = false;
  hal::Image frame_{};
  codec::ActuatorCommand newest_{};      // the newest accepted command
  hal::TimePoint newest_received_{};     // and its receive time
  bool have_newest_ = false;             // since start-up
  bool have_command_this_tick_ = false;  // since the last capture
  codec::ActuatorCommand applied_{};
  codec::AliveCounter policy_counter_;
  codec::AliveCounter trigger_counter_;
  codec::AliveCounter status_counter_;
  codec::AliveCounterCheck actuator_sequence_;
  PlantCounters counters_{};
};

}  // namespace erm::sim
