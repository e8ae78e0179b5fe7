#pragma once
// The simulated vehicle as the firmware sees it over CAN: the policy ECU (the autopilot, the
// trained policy's stand-in) sends its command, the test bench sends the manual trigger, the
// vehicle's sensors send its motion (VehicleStatus), the camera publishes its frame, and the
// actuators take the firmware's actuator command, each
// message checked as a real actuator gateway would (ID, length, CRC, alive counter).
//
// One tick of the plant, around the firmware's tick at the same instant:
//   publish(now)  the camera frame of the current state, the policy command, the vehicle
//                 status, the test trigger
//   advance()     the newest accepted actuator command drives the next 50 ms of physics
// With no accepted command since the last advance, the actuators apply their own safe state
// (full brake, wheels straight) and count it: the firmware must never be silently bypassed.
// No heap and no exceptions per tick; the bus and the simulator are the caller's.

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
  std::uint64_t actuator_missing = 0;   // ticks without an accepted command: safe state applied
  std::uint64_t send_failed = 0;        // policy, status or trigger frames the bus refused
};

class VehiclePlant {
 public:
  // manual_trigger_distance_m: the test bench raises the trigger once the obstacle is this
  // close along the lane (Test 2); negative: no test bench on the bus.
  VehiclePlant(ScenarioWorld& world, hal::CanPort& bus, double manual_trigger_distance_m = -1.0) noexcept;

  // Renders nothing: the frame of the current state is already in frame() (the constructor
  // renders the first). Stamps it `now` and sends the policy command and the trigger.
  void publish(hal::TimePoint now) noexcept;
  // Takes the actuator commands that arrived, applies the newest accepted one for one tick,
  // renders the new state's frame. Returns the step's events.
  StepResult advance() noexcept;

  const hal::Image& frame() const noexcept { return frame_; }
  const codec::ActuatorCommand& applied() const noexcept { return applied_; }  // the last tick's
  const PlantCounters& counters() const noexcept { return counters_; }
  bool done() const noexcept { return world_.simulator.episode().done(); }

 private:
  ScenarioWorld& world_;
  hal::CanPort& bus_;
  double manual_trigger_distance_m_;
  hal::Image frame_{};
  codec::ActuatorCommand applied_{};
  codec::AliveCounter policy_counter_;
  codec::AliveCounter trigger_counter_;
  codec::AliveCounter status_counter_;
  codec::AliveCounterCheck actuator_sequence_;
  PlantCounters counters_{};
};

}  // namespace erm::sim
