// The lockstep handshake between erm and a simulated vehicle in another process
// (runtime/ecu/lockstep.hpp, sim/plant/vehicle_plant.hpp), with each node on its own side of a
// bus and of the shared-memory camera, interleaved on one thread: the vehicle publishes its
// frame and messages, erm's ports say when the tick is complete, the node ticks, the vehicle
// applies only the command that echoes its frame. Over the loopback bus here (whose clock is
// deliberately another host's: the handshake must not need it); over vcan in the HIL bench.
//
// The claim: the same ticks, decisions and outcome as the in-process run of the same scenario,
// seed and configuration, for scenarios 1 and 6 with bo.

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/camera/shm_frame_channel.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/ecu/ecu_config.hpp"
#include "runtime/ecu/lockstep.hpp"
#include "runtime/ecu/startup.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/plant/vehicle_plant.hpp"
#include "sim/scenario/scenario.hpp"

using namespace erm;

namespace {

constexpr auto kPeriod = std::chrono::milliseconds(50);
constexpr std::size_t kMaxTicks = 2000;

sim::Scenario scenario(int id) {
  return sim::load_scenario(std::string(ERM_SCENARIO_DIR) + "/scenario_" + std::to_string(id) + ".json");
}

executive::ObservationModel& shipped_model() {
  static const auto model = model_io::load_observation_model(ERM_MODEL_PATH);
  return *model;
}

// erm-ecu's configuration as shipped, with the ULe of the scenario's location.
ecu::EcuConfig config_for(const sim::Scenario& s) {
  ecu::EcuConfig config;
  config.supervisor.detector.ule = sim::read_threshold(ERM_THRESHOLDS_PATH, s.location, sim::ule_key_for(config.supervisor));
  REQUIRE(ecu::validate(config).empty());
  return config;
}

struct Run {
  std::vector<executive::TickOutput> outputs;
  std::vector<codec::ActuatorCommand> applied;
  sim::Outcome outcome;
  sim::PlantCounters plant;
};

// The in-process run, as erm-sim ecu's: one loopback bus on the tick's clock, a frame mailbox.
Run in_process(const sim::Scenario& s) {
  const ecu::EcuConfig config = config_for(s);
  drivers::SimulatedClock clock;
  sim::ScenarioWorld world(s, 1, 0, 20.0);
  drivers::LoopbackCanBus bus(clock);
  drivers::FrameMailbox camera;
  const auto responder = ecu::make_configured_responder(config);
  REQUIRE(responder.ok());
  sim::VehiclePlant plant(world, bus.node_b());
  ecu::Ecu node(shipped_model(), *responder.value(), camera, bus.node_a(), clock);
  REQUIRE(node.configure(config.supervisor) == base::Status::ok);
  Run run;
  while (!plant.done() && run.outputs.size() < kMaxTicks) {
    camera.publish(plant.capture(clock.now()));
    plant.send_messages();
    run.outputs.push_back(node.tick());
    (void)plant.advance(clock.now());
    run.applied.push_back(plant.applied());
    clock.advance(kPeriod);
  }
  run.outcome = world.simulator.episode().outcome();
  run.plant = plant.counters();
  return run;
}

// The two nodes of erm-sim serve and erm-ecu --lockstep, each with its own clock.
struct TwoNodes {
  explicit TwoNodes(const sim::Scenario& s)
      : config(config_for(s)),
        world(std::make_unique<sim::ScenarioWorld>(s, 1, 0, 20.0)),
        wire_clock(hal::TimePoint{std::chrono::hours(1000)}),  // the bus's stamps: not the simulation's time line
        bus(wire_clock),
        channel("/erm-test-lockstep-" + std::to_string(::getpid())),
        writer(take(drivers::ShmFrameWriter::create(channel))),
        reader(take(drivers::ShmFrameReader::open(channel))),
        ports(std::make_unique<ecu::LockstepPorts>(bus.node_a(), *reader)),
        responder(take(ecu::make_configured_responder(config))),
        plant(std::make_unique<sim::VehiclePlant>(*world, bus.node_b())),
        node(std::make_unique<ecu::Ecu>(shipped_model(), *responder, ports->camera(), ports->bus(), ports->clock())) {
    REQUIRE(node->configure(config.supervisor) == base::Status::ok);
    plant->set_lockstep(true);
  }

  template <class T>
  static T take(base::Expected<T> result) {
    if (!result.ok()) FAIL(result.error());
    return std::move(result).take();
  }

  // The vehicle's first half of tick k: frame, then messages (VehicleStatus last).
  void vehicle_publishes() {
    writer->publish(plant->capture(vehicle_clock.now()));
    plant->send_messages();
  }
  // The vehicle's second half: the physics step, and the simulation's time moves on.
  void vehicle_advances() {
    (void)plant->advance(vehicle_clock.now());
    run.applied.push_back(plant->applied());
    vehicle_clock.advance(kPeriod);
  }

  void run_to_end() {
    while (!plant->done() && run.outputs.size() < kMaxTicks) {
      vehicle_publishes();
      REQUIRE(ports->poll() == ecu::LockstepPoll::ready);
      run.outputs.push_back(node->tick());
      REQUIRE(plant->receive_commands());  // the command echoing this frame is in
      vehicle_advances();
    }
    run.outcome = world->simulator.episode().outcome();
    run.plant = plant->counters();
  }

  ecu::EcuConfig config;
  std::unique_ptr<sim::ScenarioWorld> world;
  drivers::SimulatedClock vehicle_clock;
  drivers::SimulatedClock wire_clock;
  drivers::LoopbackCanBus bus;
  std::string channel;
  std::unique_ptr<drivers::ShmFrameWriter> writer;
  std::unique_ptr<drivers::ShmFrameReader> reader;
  std::unique_ptr<ecu::LockstepPorts> ports;
  std::unique_ptr<bo::Responder> responder;
  std::unique_ptr<sim::VehiclePlant> plant;
  std::unique_ptr<ecu::Ecu> node;
  Run run;
};

bool same_number(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void require_same_run(const Run& a, const Run& b) {
  REQUIRE(a.outputs.size() == b.outputs.size());
  for (std::size_t k = 0; k < a.outputs.size(); ++k) {
    const auto& x = a.outputs[k];
    const auto& y = b.outputs[k];
    CAPTURE(k);
    REQUIRE(x.tick == y.tick);
    REQUIRE(x.now == y.now);
    REQUIRE((x.action.a1 == y.action.a1 && x.action.a2 == y.action.a2));
    REQUIRE(same_number(x.error, y.error));
    REQUIRE(same_number(x.margin, y.margin));
    REQUIRE(x.response_step == y.response_step);
    REQUIRE(x.flags == y.flags);
    REQUIRE(x.state == y.state);
    REQUIRE(x.responder_status == y.responder_status);
    REQUIRE((a.applied[k].action.a1 == b.applied[k].action.a1 && a.applied[k].action.a2 == b.applied[k].action.a2));
  }
  REQUIRE(a.outcome.end == b.outcome.end);
  REQUIRE(a.outcome.ticks == b.outcome.ticks);
  REQUIRE(a.outcome.trigger_tick == b.outcome.trigger_tick);
  REQUIRE(a.outcome.collision.has_value() == b.outcome.collision.has_value());
  REQUIRE(a.outcome.min_clearance_m == b.outcome.min_clearance_m);
}

}  // namespace

TEST_CASE("lockstep over the bus and shared memory: the in-process run's ticks, actions and outcome", "[lockstep][integration]") {
  for (const int id : {1, 6}) {
    CAPTURE(id);
    const sim::Scenario s = scenario(id);
    const Run reference = in_process(s);
    TwoNodes two(s);
    two.run_to_end();
    require_same_run(reference, two.run);
    // The run did respond (the claim is not about idle driving), and every tick had its command.
    REQUIRE(reference.outcome.trigger_tick.has_value());
    REQUIRE(two.run.plant.actuator_missing == 0);
    REQUIRE(two.run.plant.actuator_stale == 0);
    REQUIRE(two.ports->counters().frames_missing == 0);
    REQUIRE(two.ports->counters().ticks_ready == two.run.outputs.size());
  }
}

TEST_CASE("lockstep: erm waits for the tick's VehicleStatus, whatever came before it", "[lockstep]") {
  TwoNodes two(scenario(1));
  two.writer->publish(two.plant->capture(two.vehicle_clock.now()));
  REQUIRE(two.ports->poll() == ecu::LockstepPoll::waiting);  // nothing yet
  two.bus.node_b().try_send(codec::encode(codec::PolicyCommand{{0.7, 0.5}}, 0));
  REQUIRE(two.ports->poll() == ecu::LockstepPoll::waiting);  // the policy alone does not close the tick
  REQUIRE_FALSE(two.plant->receive_commands());              // and erm has not answered
  two.plant->send_messages();
  REQUIRE(two.ports->poll() == ecu::LockstepPoll::ready);
  const executive::TickOutput out = two.node->tick();
  // Both policy commands reached the node, stamped with the frame's capture time, not the bus's.
  REQUIRE(two.node->counters().policy_accepted == 1);  // the second repeats counter 0: refused
  REQUIRE(two.node->counters().rejected_counter == 1);
  REQUIRE(out.now == two.vehicle_clock.now());
  REQUIRE(two.plant->receive_commands());
}

TEST_CASE("lockstep: a command answering an older frame is not applied; the vehicle brakes", "[lockstep]") {
  TwoNodes two(scenario(1));
  two.vehicle_publishes();
  REQUIRE(two.ports->poll() == ecu::LockstepPoll::ready);
  (void)two.node->tick();
  two.vehicle_advances();
  REQUIRE(two.plant->counters().actuator_missing == 0);

  // Tick 1: the messages, but the frame is lost: erm ticks on frame 0 and echoes 0.
  (void)two.plant->capture(two.vehicle_clock.now());
  two.plant->send_messages();
  REQUIRE(two.ports->poll() == ecu::LockstepPoll::ready);
  REQUIRE(two.ports->counters().frames_missing == 1);
  (void)two.node->tick();
  REQUIRE_FALSE(two.plant->receive_commands());
  REQUIRE(two.plant->counters().actuator_stale == 1);
  two.vehicle_advances();
  REQUIRE(two.plant->counters().actuator_missing == 1);
  REQUIRE(two.plant->applied().action.a1 == hal::kSafeAction.a1);  // full brake
  REQUIRE(two.plant->applied().action.a2 == hal::kSafeAction.a2);
}

TEST_CASE("real time: the vehicle holds the newest command 150 ms, then brakes", "[plant]") {
  const sim::Scenario s = scenario(1);
  drivers::SimulatedClock clock;
  sim::ScenarioWorld world(s, 1, 0, 20.0);
  drivers::LoopbackCanBus bus(clock);
  sim::VehiclePlant plant(world, bus.node_b());
  const codec::ActuatorCommand throttle{{1.0, 0.5}, codec::kSupervisorMonitoring, 0, 0};  // a1 = 1 is exact on the wire
  REQUIRE(bus.node_a().try_send(codec::encode(throttle, 0)) == base::Status::ok);
  for (int k = 0; k <= 4; ++k) {  // the command arrived at t = 0; ticks at 0, 50, ..., 200 ms
    CAPTURE(k);
    (void)plant.capture(clock.now());
    (void)plant.advance(clock.now());
    const bool held = k <= 3;  // at most 150 ms old
    REQUIRE(plant.applied().action.a1 == (held ? 1.0 : hal::kSafeAction.a1));
    clock.advance(kPeriod);
  }
  REQUIRE(plant.counters().actuator_held == 3);
  REQUIRE(plant.counters().actuator_missing == 1);
}
