// The firmware node in closed loop with the simulated vehicle over the loopback CAN bus: the
// shipped int8 VAE, the detector, the responders, the codec on both ends. What the plant
// applies must be what the supervisor chose; a silent policy ECU or corrupted frames must end
// in the failsafe or be refused; the direct closed loop of the experiments (no bus) must agree;
// and a whole episode must not touch the heap.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "algorithms/bo/responder_registry.hpp"
#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "runtime/codec/crc8.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "sim/experiment/closed_loop.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/plant/vehicle_plant.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;

namespace {

sim::Scenario scenario(int id) {
  return sim::load_scenario(std::string(ERM_SCENARIO_DIR) + "/scenario_" + std::to_string(id) + ".json");
}

// Location A's ULe, calibrated with the shipped model (runtime/models/vae.thresholds.json).
double ule_location_a() {
  static const double ule = sim::read_thresholds(ERM_THRESHOLDS_PATH).at('A');
  return ule;
}

executive::ObservationModel& shipped_model() {
  static const auto model = model_io::load_observation_model(ERM_MODEL_PATH);
  return *model;
}

// A CAN port between the plant and the bus that can lose or corrupt the plant's policy
// commands: a silent policy ECU, or a noisy wire.
class FaultyWire final : public hal::CanPort {
 public:
  explicit FaultyWire(hal::CanPort& inner) : inner_(inner) {}
  base::Status try_send(const hal::CanFrame& frame) noexcept override {
    if (frame.id == codec::kPolicyCommandId) {
      ++policy_frames;
      if (silent_from != 0 && policy_frames >= silent_from) return base::Status::ok;  // lost on the wire
      if (corrupt_every != 0 && policy_frames % corrupt_every == 0) {
        hal::CanFrame bad = frame;
        bad.data[1] ^= 0x10;
        ++corrupted;
        return inner_.try_send(bad);
      }
    }
    return inner_.try_send(frame);
  }
  base::Status try_receive(hal::CanFrame& out) noexcept override { return inner_.try_receive(out); }
  hal::CanErrorState error_state() const noexcept override { return inner_.error_state(); }

  std::uint64_t policy_frames = 0, silent_from = 0, corrupt_every = 0, corrupted = 0;

 private:
  hal::CanPort& inner_;
};

// One scenario run: node and plant on the bus, in lockstep, every tick recorded.
struct Rig {
  Rig(const sim::Scenario& s, const std::string& responder_name, double speed_kmh, double manual_distance_m = -1.0)
      : world(std::make_unique<sim::ScenarioWorld>(s, 1, 0, speed_kmh)),
        bus(clock),
        wire(bus.node_b()),
        responder(bo::make_responder(responder_name, 1)),
        plant(std::make_unique<sim::VehiclePlant>(*world, wire, manual_distance_m)),
        node(std::make_unique<ecu::Ecu>(shipped_model(), *responder, camera, bus.node_a(), clock)) {
    executive::SupervisorConfig config;
    config.detector.ule = manual_distance_m >= 0.0 ? detection::kUleNeverFires : ule_location_a();
    config.recovery_ticks = 1;  // as the experiments: monitoring from the first healthy tick
    REQUIRE(node->configure(config) == base::Status::ok);
    outputs.reserve(2000);
    applied.reserve(2000);
  }

  // Publish, tick, apply: the order of erm-ecu's in-process task.
  void tick() noexcept {
    camera.publish(plant->capture(clock.now()));
    plant->send_messages();
    outputs.push_back(node->tick());
    (void)plant->advance(clock.now());
    applied.push_back(plant->applied());
    clock.advance(std::chrono::milliseconds(50));
  }
  void run_to_end() noexcept {
    while (!plant->done() && outputs.size() < 2000) tick();
  }
  const sim::Outcome& outcome() const { return world->simulator.episode().outcome(); }

  drivers::SimulatedClock clock;
  std::unique_ptr<sim::ScenarioWorld> world;
  drivers::LoopbackCanBus bus;
  FaultyWire wire;
  drivers::FrameMailbox camera;
  std::unique_ptr<bo::Responder> responder;
  std::unique_ptr<sim::VehiclePlant> plant;
  std::unique_ptr<ecu::Ecu> node;
  std::vector<executive::TickOutput> outputs;
  std::vector<codec::ActuatorCommand> applied;
};

}  // namespace

TEST_CASE("ecu over CAN: the plant applies exactly what the supervisor chose, every tick", "[ecu][integration]") {
  const sim::Scenario s = scenario(1);
  Rig rig(s, "bo", 20.0);
  // The first campaign's end rule: the run goes on after a stop, so every response runs its 30 steps.
  rig.world->simulator.episode().set_end_rule(sim::EndRule::first_campaign());
  rig.run_to_end();
  REQUIRE(rig.plant->done());
  const std::size_t ticks = rig.outputs.size();
  CHECK(rig.node->counters().frames_received == ticks);
  CHECK(rig.node->counters().policy_accepted == ticks);
  CHECK(rig.node->counters().actuator_sent == ticks);
  CHECK(rig.node->counters().rejected_format + rig.node->counters().rejected_counter == 0);
  CHECK(rig.plant->counters().actuator_accepted == ticks);
  CHECK(rig.plant->counters().actuator_rejected == 0);
  CHECK(rig.plant->counters().actuator_missing == 0);
  std::size_t responding = 0;
  for (std::size_t k = 0; k < ticks; ++k) {
    const auto& out = rig.outputs[k];
    const auto& got = rig.applied[k];
    // The u16 signal: half a step of 1/65535.
    REQUIRE(std::abs(got.action.a1 - out.action.a1) <= 0.5 / 65535.0 + 1e-12);
    REQUIRE(std::abs(got.action.a2 - out.action.a2) <= 0.5 / 65535.0 + 1e-12);
    REQUIRE(got.supervisor_state == static_cast<std::uint8_t>(out.state));
    REQUIRE(got.response_step == out.response_step);
    responding += out.state == executive::SupervisorState::responding ? 1 : 0;
  }
  // The detector fired on the approach (scenario 1's car lifts e_t well above ULe A).
  CHECK(responding >= 30);
  CHECK(rig.outcome().trigger_tick.has_value());
}

TEST_CASE("ecu over CAN agrees with the experiments' direct closed loop", "[ecu][integration]") {
  // Same scenario, draw, model and responder; the only difference is the bus (actions
  // quantised to 1/65535). Full brake at the detector's trigger: the physics decides.
  const sim::Scenario s = scenario(1);
  Rig rig(s, "brake", 20.0);
  rig.run_to_end();

  sim::RunSpec spec;
  spec.scenario = &s;
  spec.ule = ule_location_a();
  spec.responder = "brake";
  const sim::RunRecord direct = sim::run_closed_loop(spec, shipped_model());
  REQUIRE(rig.outcome().trigger_tick.has_value());
  CHECK(direct.triggered);
  CHECK(*rig.outcome().trigger_tick == direct.trigger_tick);
  CHECK(sim::to_string(rig.outcome().end) == direct.end);
  CHECK(rig.outcome().ticks == direct.ticks);
}

TEST_CASE("ecu over CAN: the test bench's manual trigger starts the response at its distance", "[ecu][integration]") {
  const sim::Scenario s = scenario(1);
  Rig rig(s, "brake", 30.0, s.manual_trigger_distance_m);
  rig.run_to_end();
  REQUIRE(rig.outcome().at_trigger.has_value());
  CHECK(rig.outcome().at_trigger->along_lane_m <= s.manual_trigger_distance_m);
  CHECK(rig.outcome().at_trigger->along_lane_m > s.manual_trigger_distance_m - 1.0);  // within two ticks at 30 km/h
  CHECK(rig.node->counters().trigger_accepted == rig.outputs.size());
  bool manual = false;
  const auto& log = rig.node->supervisor().transitions();
  for (std::size_t i = 0; i < log.size(); ++i)
    manual = manual || log[i].reason == executive::TransitionReason::manual_trigger;
  CHECK(manual);
}

TEST_CASE("ecu over CAN: a silent policy ECU sends the vehicle into the failsafe's full brake", "[ecu][integration]") {
  const sim::Scenario s = scenario(4);
  Rig rig(s, "none", 20.0);
  rig.wire.silent_from = 40;  // the 40th policy command and all after it are lost
  rig.run_to_end();
  // Commands 1..39 arrived (ticks 0..38); the last one is fresh up to 100 ms, inclusive:
  // ticks 39 and 40 still monitor, tick 41 is the failsafe.
  REQUIRE(rig.outputs.size() > 45);
  CHECK(rig.outputs[40].state != executive::SupervisorState::failsafe);
  CHECK(rig.outputs[41].state == executive::SupervisorState::failsafe);
  CHECK(executive::has(rig.outputs[41].flags, executive::TickFlag::policy_stale));
  for (std::size_t k = 41; k < rig.outputs.size(); ++k) {
    REQUIRE(rig.outputs[k].state == executive::SupervisorState::failsafe);
    REQUIRE(rig.applied[k].action.a1 == 0.0);  // full brake
    REQUIRE(rig.applied[k].action.a2 == Approx(0.5).margin(1e-5));
  }
  // It stops long before scenario 4's obstacle, 60 +- 10 m ahead: no collision, and held up
  // there until the episode's end (D4: a standstill far short of the obstacle is not a success).
  CHECK(rig.outcome().end == sim::EndReason::held_up);
  CHECK_FALSE(rig.outcome().collision);
}

TEST_CASE("ecu over CAN: bus-off is a fault at once; the actuators' own rule brakes; both recover with the bus", "[ecu][integration]") {
  using executive::SupervisorState;
  Rig rig(scenario(4), "none", 20.0);
  for (int k = 0; k < 30; ++k) rig.tick();
  REQUIRE(rig.outputs.back().state == SupervisorState::monitoring);
  rig.bus.set_bus_off(true);
  for (int k = 0; k < 4; ++k) rig.tick();  // ticks 30..33
  // At once, though the last policy command (tick 29) is still fresh at tick 30.
  CHECK_FALSE(executive::has(rig.outputs[30].flags, executive::TickFlag::policy_stale));
  for (std::size_t k = 30; k < 34; ++k) {
    CAPTURE(k);
    REQUIRE(rig.outputs[k].state == SupervisorState::failsafe);
    REQUIRE(executive::has(rig.outputs[k].flags, executive::TickFlag::bus_off));
  }
  CHECK(rig.node->supervisor().transitions().back().reason == executive::TransitionReason::bus_off);
  // The actuators heard nothing: the last command held for 150 ms (ticks 30..32), then brake.
  CHECK(rig.plant->counters().actuator_held == 3);
  CHECK(rig.plant->counters().actuator_missing == 1);
  CHECK(rig.applied[33].action.a1 == 0.0);
  rig.bus.set_bus_off(false);
  // Tick 34: each end's alive counter jumped by the 4 frames lost on the bus, more than the
  // check's 2: both re-synchronise on that frame and refuse it (runtime/codec/alive_counter.hpp).
  rig.tick();
  CHECK(rig.outputs[34].state == SupervisorState::failsafe);
  CHECK(rig.node->counters().rejected_counter == 2);  // the policy command and the vehicle status
  CHECK(rig.plant->counters().actuator_rejected == 1);
  CHECK(rig.plant->counters().actuator_missing == 2);
  // Tick 35: in sequence again, one healthy tick (the rig's recovery_ticks): monitoring.
  rig.tick();
  CHECK(rig.outputs[35].state == SupervisorState::monitoring);
  CHECK(rig.node->supervisor().transitions().back().reason == executive::TransitionReason::inputs_recovered);
  CHECK(rig.plant->counters().actuator_missing == 2);
}

TEST_CASE("ecu over CAN: corrupted policy commands are refused and counted, the rest pass", "[ecu][integration]") {
  const sim::Scenario s = scenario(4);
  Rig rig(s, "none", 20.0);
  rig.wire.corrupt_every = 10;
  for (int k = 0; k < 200; ++k) rig.tick();
  const auto& c = rig.node->counters();
  CHECK(rig.wire.corrupted == 20);
  CHECK(c.rejected_format == 20);
  CHECK(c.policy_accepted == 180);
  // Each refused frame is a lost counter value for the frame after it; the 200th, the last
  // sent, has none after it.
  CHECK(c.counter_gaps == 19);
  // One lost command is within the 100 ms timeout: never a failsafe after start-up.
  for (std::size_t k = 1; k < rig.outputs.size(); ++k) REQUIRE(rig.outputs[k].state != executive::SupervisorState::failsafe);
}

TEST_CASE("ecu node: every refused frame is counted by its kind", "[ecu]") {
  drivers::SimulatedClock clock;
  drivers::LoopbackCanBus bus(clock);
  drivers::FrameMailbox camera;
  const auto responder = bo::make_responder("none", 1);
  ecu::Ecu node(shipped_model(), *responder, camera, bus.node_a(), clock);
  hal::CanPort& peer = bus.node_b();
  const auto send = [&](const hal::CanFrame& f) { REQUIRE(peer.try_send(f) == base::Status::ok); };
  const auto reseal = [](hal::CanFrame f) {  // the CRC made right again after an edit (erm.dbc's rule)
    std::array<std::uint8_t, 9> covered{static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8)};
    std::copy(f.data.begin(), f.data.begin() + 7, covered.begin() + 2);
    f.data[codec::kCrcByte] = codec::crc8_sae_j1850(covered);
    return f;
  };
  const hal::CanFrame policy0 = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 0);
  send(policy0);                                             // initial: accepted
  send(policy0);                                             // the same counter again
  send(codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 6));  // a jump of 6: refused, re-synchronised
  send(codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 7));  // in sequence again: accepted
  hal::CanFrame bad_crc = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 8);
  bad_crc.data[0] ^= 0x01;
  send(bad_crc);
  hal::CanFrame short_frame = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 8);
  short_frame.length = 7;
  send(short_frame);
  hal::CanFrame reserved = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 8);
  reserved.data[4] = 0x01;
  send(reseal(reserved));
  hal::CanFrame extended = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 8);
  extended.extended_id = true;
  send(extended);
  hal::CanFrame fd = codec::encode(codec::PolicyCommand{{0.6, 0.5}}, 8);
  fd.fd = true;
  send(fd);
  send(codec::encode(codec::ActuatorCommand{}, 0));  // our own IDs, from someone else
  send(codec::encode(codec::ErmStatus{}, 0));
  hal::CanFrame unknown;
  unknown.id = 0x555;
  unknown.length = 8;
  send(unknown);
  (void)node.tick();

  const ecu::PortCounters& c = node.counters();
  const auto by = [&](codec::DecodeError e) { return c.rejected_by_reason[static_cast<std::size_t>(e)]; };
  CHECK(c.policy_accepted == 2);
  CHECK(c.counter_repeated == 1);
  CHECK(c.counter_out_of_sequence == 1);
  CHECK(c.rejected_counter == 2);
  CHECK(by(codec::DecodeError::crc_mismatch) == 1);
  CHECK(by(codec::DecodeError::wrong_length) == 1);
  CHECK(by(codec::DecodeError::reserved_not_zero) == 1);
  CHECK(by(codec::DecodeError::not_classic) == 1);
  CHECK(c.rejected_format == 4);
  CHECK(c.id_conflicts == 2);
  CHECK(c.foreign_frames == 2);  // the extended ID and 0x555
}

TEST_CASE("ecu over CAN: a whole episode (plant + node, GP-UCB responses) allocates nothing", "[ecu][integration][alloc]") {
  const sim::Scenario s = scenario(1);
  Rig rig(s, "bo", 20.0);
  // The first campaign's end rule: the run goes on after a stop, so every response runs its 30 steps.
  rig.world->simulator.episode().set_end_rule(sim::EndRule::first_campaign());
  rig.tick();  // start-up: the first tick may settle lazily initialised state
  {
    test::AllocationScope control;
    auto* leak = new int(1);
    CHECK(control.allocations() == 1);  // the counter sees the heap
    delete leak;
  }
  test::AllocationScope scope;
  rig.run_to_end();
  CHECK(scope.allocations() == 0);
  std::size_t responding = 0;
  for (const auto& out : rig.outputs) responding += out.response_step > 0 ? 1 : 0;
  CHECK(responding >= 30);  // the GP-UCB responder ran inside the counted scope
}

namespace {

// e_t that climbs for 20 ticks every 200, so the detector keeps firing and the responder runs.
class RisingEveryFewSeconds final : public executive::ObservationModel {
 public:
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept override {
    const std::uint32_t phase = frame.sequence % 200;
    return phase < 180 ? 100.0 : 100.0 + 40.0 * (phase - 179);
  }
};

}  // namespace

TEST_CASE("ecu node: 10,000 ticks over the bus with GP-UCB responses allocate nothing", "[ecu][alloc]") {
  // The node's own path (camera port, CAN drain and checks, supervisor, GP-UCB, actuator frame)
  // without the renderer: a feeder stands in for the vehicle.
  RisingEveryFewSeconds model;
  auto responder = bo::make_responder("bo", 1);
  drivers::SimulatedClock clock;
  drivers::LoopbackCanBus bus(clock);
  drivers::FrameMailbox camera;
  ecu::Ecu node(model, *responder, camera, bus.node_a(), clock);
  executive::SupervisorConfig config;
  config.detector.ule = 300.0;
  config.recovery_ticks = 1;
  REQUIRE(node.configure(config) == base::Status::ok);
  auto frame = std::make_unique<hal::Image>();
  codec::AliveCounter counter, status_counter;
  codec::PolicyCommand policy;
  policy.action = {0.6, 0.5};
  hal::CanFrame received;
  std::uint64_t responding = 0, actuator_frames = 0, status_frames = 0;
  const auto one_tick = [&](std::uint32_t k) {
    frame->sequence = k;
    frame->timestamp = clock.now();
    camera.publish(*frame);
    (void)bus.node_b().try_send(codec::encode(policy, counter.next()));
    (void)bus.node_b().try_send(codec::encode(hal::VehicleStatus{5.56, 0.0, 0.0}, status_counter.next()));
    const executive::TickOutput out = node.tick();
    responding += out.response_step > 0 ? 1 : 0;
    while (bus.node_b().try_receive(received) == base::Status::ok) {
      actuator_frames += received.id == codec::kActuatorCommandId ? 1 : 0;
      if (received.id != codec::kErmStatusId) continue;
      // ErmStatus says what the tick's record says (e_t to its 0.25 resolution).
      codec::ErmStatus status;
      std::uint8_t alive = 0;
      const bool same = codec::decode(received, status, alive) == base::Status::ok &&
                        status.supervisor_state == static_cast<std::uint8_t>(out.state) &&
                        status.response_step == out.response_step &&
                        (std::isnan(out.error) ? std::isnan(status.error) : std::abs(status.error - out.error) <= 0.125);
      status_frames += same ? 1 : 0;
    }
    clock.advance(std::chrono::milliseconds(50));
  };
  one_tick(0);  // start-up
  test::AllocationScope scope;
  for (std::uint32_t k = 1; k <= 10'000; ++k) one_tick(k);
  CHECK(scope.allocations() == 0);
  CHECK(actuator_frames == 10'001);
  CHECK(status_frames == 10'001);  // an ErmStatus that agrees with the tick follows every actuator command
  CHECK(node.counters().policy_accepted == 10'001);
  CHECK(responding >= 30 * 40);  // a response in (nearly) every 200-tick cycle
}
