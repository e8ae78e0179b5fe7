// erm-sim serve: the simulated vehicle of one scenario as its own process -- world, vehicle,
// autopilot (the policy ECU), test bench and camera -- on a CAN interface and the shared-memory
// camera, for erm-ecu in another process. Each tick it publishes the camera frame, then
// PolicyCommand, TestTrigger (Test 2) and VehicleStatus, and applies erm's ActuatorCommand by the
// actuators' rule (sim/plant/vehicle_plant.hpp). At the end it reports the outcome as
// erm-sim scenario does.
//
// Lockstep by default: the simulation's clock, and each tick waits for the command echoing its
// frame (runtime/ecu/lockstep.hpp: erm-ecu --lockstep). --realtime: 20 Hz on CLOCK_MONOTONIC;
// the newest command is applied while at most 150 ms old, else the vehicle brakes.

#include <poll.h>
#include <charconv>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>

#include "drivers/camera/shm_frame_channel.hpp"
#include "drivers/can_log/candump_log.hpp"
#include "drivers/clock/posix_clock.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "drivers/socketcan/socketcan_port.hpp"
#include "hal/types/time.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/executive/fixed_rate_loop.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "sim/plant/vehicle_plant.hpp"
#include "sim/scenario/paper_test.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/tools/erm_sim/scenario_run.hpp"

namespace erm::sim_tool {
namespace {

constexpr int kPollSlice_ms = 20;

volatile std::sig_atomic_t g_stop = 0;
executive::FixedRateLoop* g_loop = nullptr;
extern "C" void on_serve_signal(int) {
  g_stop = 1;
  if (g_loop) g_loop->request_stop();
}

// A fault on the last `for_ticks` ticks of every `every` (0: never).
struct Every {
  std::uint64_t every = 0, for_ticks = 0;
  bool covers(std::uint64_t tick) const noexcept { return every > 0 && tick % every >= every - for_ticks; }
};

// The vehicle, its camera channel and its clock: one tick in the two halves around erm's.
struct Vehicle {
  sim::VehiclePlant& plant;
  drivers::ShmFrameWriter& camera;
  const hal::Clock& clock;
  std::uint64_t ticks = 0;
  Every silence{};  // --policy-silence: no PolicyCommand on these ticks
  Every freeze{};   // --camera-freeze: no camera frame on these ticks (real time only)

  void publish() noexcept {
    plant.set_policy_silent(silence.covers(ticks));
    // The frame before the messages: the handshake's order. A frozen camera publishes nothing,
    // so erm-ecu's newest frame ages as it would behind a stuck camera.
    if (!freeze.covers(ticks)) camera.publish(plant.capture(clock.now()));
    plant.send_messages();
  }
  void advance() noexcept {
    (void)plant.advance(clock.now());
    ++ticks;
  }
};

// Lockstep: each tick waits (on the socket) up to `wait` for erm's answer to its frame.
void run_lockstep(Vehicle& vehicle, drivers::SimulatedClock& clock, int socket, std::chrono::milliseconds wait,
                  std::uint64_t max_ticks) {
  while (!vehicle.plant.done() && !g_stop && (max_ticks == 0 || vehicle.ticks < max_ticks)) {
    vehicle.publish();
    const auto deadline = std::chrono::steady_clock::now() + wait;
    while (!vehicle.plant.receive_commands()) {
      if (g_stop) return;
      if (std::chrono::steady_clock::now() >= deadline)
        throw cli::InputError("lockstep: no ActuatorCommand answered frame " + std::to_string(vehicle.plant.frame().sequence) +
                              " within " + std::to_string(wait.count()) + " ms (start erm-ecu --lockstep first)");
      pollfd fd{socket, POLLIN, 0};
      (void)::poll(&fd, 1, kPollSlice_ms);
    }
    vehicle.advance();
    clock.advance(hal::kTickPeriod);
  }
}

// --OPTION EVERY:FOR, FOR <= EVERY (ticks; 0:0: never).
// from_chars: digits only (no sign, no spaces) and an overflow is an error, not a clamped count.
Every parse_every(const std::string& option, const std::string& text) {
  const auto refuse = [&] {
    return cli::UsageError("--" + option + ": expected EVERY:FOR with FOR <= EVERY (ticks), got " + cli::quote(text));
  };
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw refuse();
  const auto count = [&](const char* first, const char* last) {
    std::uint64_t n = 0;
    const auto [end, ec] = std::from_chars(first, last, n);
    if (first == last || ec != std::errc() || end != last) throw refuse();
    return n;
  };
  const std::uint64_t every = count(text.data(), text.data() + colon);
  const std::uint64_t period_for = count(text.data() + colon + 1, text.data() + text.size());
  if (period_for > every) throw refuse();
  return {every, period_for};
}

// Real time: at each release the physics step with the newest command, then the new frame.
class RealTimeVehicle final : public executive::PeriodicTask {
 public:
  RealTimeVehicle(Vehicle& vehicle, executive::FixedRateLoop& loop) noexcept : vehicle_(vehicle), loop_(loop) {}
  void run(const executive::TickTiming& timing) noexcept override {
    if (timing.index > 0) vehicle_.advance();
    if (vehicle_.plant.done()) return loop_.request_stop();
    vehicle_.publish();
  }

 private:
  Vehicle& vehicle_;
  executive::FixedRateLoop& loop_;
};

}  // namespace

int serve_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim serve",
                 "The simulated vehicle of one scenario as its own process, for erm-ecu in another: camera frames\n"
                 "into shared memory, PolicyCommand, TestTrigger and VehicleStatus on CAN, erm's ActuatorCommand\n"
                 "applied. Lockstep unless --realtime (start erm-ecu --lockstep first). Prints the outcome.");
  args.option("can", "IFACE", "the CAN interface (vcan0)")
      .option("camera", "shm:NAME", "the shared-memory camera channel to create", "shm:erm-camera")
      .option("scenario", "N|FILE", "scenario number (sim/scenarios) or file", "1")
      .option("speed", "KMH", "20: Test 1, the detector triggers; 30: Test 2, the test bench triggers at the scenario's distance", "20")
      .option("seed", "S", "seed of the scenario draw", "1")
      .option("replication", "R", "which replication of the draw", "0")
      .flag("realtime", "20 Hz on CLOCK_MONOTONIC (else lockstep)")
      .option("wait-ms", "MS", "lockstep: how long a tick waits for erm's answer", "10000")
      .option("ticks", "N", "stop after N ticks (0: when the episode ends)", "0")
      .option("log", "FILE", "every frame sent and received, in candump's log format")
      .option("policy-silence", "EVERY:FOR", "fault injection: no PolicyCommand on the last FOR ticks of every EVERY", "0:0")
      .option("camera-freeze", "EVERY:FOR", "fault injection, real time: no camera frame on the last FOR ticks of every EVERY", "0:0")
      .flag("json", "print the outcome as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  if (!args.given("can")) throw cli::UsageError("--can: required (the CAN interface, e.g. vcan0)");
  const std::string camera_name = args.get("camera");
  if (camera_name.rfind("shm:", 0) != 0 || drivers::shm_channel_name(camera_name.substr(4)).empty())
    throw cli::UsageError("--camera: expected shm:NAME (a POSIX shared-memory name: 1 to 255 characters, no '/'), got " +
                          cli::quote(camera_name));
  if (args.given("log"))
    if (const std::string problem = drivers::CandumpLog::check_path(args.get("log")); !problem.empty()) throw cli::UsageError(problem);
  const auto test = sim::test_at_speed_kmh(args.get_double("speed"));
  if (!test) throw cli::UsageError("--speed: must be 20 (Test 1) or 30 (Test 2), got " + cli::quote(args.get("speed")));
  const bool realtime = args.given("realtime");
  const auto wait = std::chrono::milliseconds(args.get_int("wait-ms", 1, 3'600'000));
  const auto max_ticks = static_cast<std::uint64_t>(args.get_int("ticks", 0, 10'000'000));
  const auto replication = static_cast<std::uint32_t>(args.get_int("replication", 0, 1'000'000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const sim::Scenario scenario = sim::load_scenario(scenario_path(args.get("scenario")));
  const Every silence = parse_every("policy-silence", args.get("policy-silence"));
  const Every freeze = parse_every("camera-freeze", args.get("camera-freeze"));
  // In lockstep erm-ecu ticks on each new frame: a missing one would stop both, not test erm.
  if (freeze.every > 0 && !realtime) throw cli::UsageError("--camera-freeze: needs --realtime (in lockstep erm-ecu ticks on each frame)");

  // Start-up, everything allocated here, nothing per tick: the bus, the world, and the camera
  // channel last -- erm-ecu starts ticking when it appears, so the vehicle must be ready then.
  drivers::SocketCanConfig can_config;
  can_config.interface = args.get("can");
  can_config.receive_ids = {codec::kActuatorCommandId};
  auto can = cli::value_or_throw(drivers::SocketCanPort::open(can_config));
  drivers::SimulatedClock lockstep_clock;
  drivers::PosixClock posix_clock;
  const hal::Clock& clock = realtime ? static_cast<const hal::Clock&>(posix_clock) : lockstep_clock;
  std::unique_ptr<drivers::CandumpLog> log;
  if (args.given("log")) log = cli::value_or_throw(drivers::CandumpLog::open(args.get("log"), can_config.interface));
  std::optional<drivers::LoggedCanPort> logged;
  if (log) logged.emplace(*can, clock, *log, realtime ? drivers::ReceiveStamp::receive_time : drivers::ReceiveStamp::clock);
  hal::CanPort& bus = logged ? static_cast<hal::CanPort&>(*logged) : *can;

  auto world = std::make_unique<sim::ScenarioWorld>(scenario, seed, replication, sim::target_speed_kmh(*test));
  auto plant = std::make_unique<sim::VehiclePlant>(*world, bus, sim::manual_trigger(*test) ? scenario.manual_trigger_distance_m : -1.0);
  plant->set_lockstep(!realtime);
  auto camera = cli::value_or_throw(drivers::ShmFrameWriter::create(camera_name.substr(4)));
  Vehicle vehicle{*plant, *camera, clock, 0, silence, freeze};
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal, on_serve_signal);
  if (realtime) {
    executive::FixedRateLoop loop(posix_clock, hal::kTickPeriod);
    RealTimeVehicle task(vehicle, loop);
    g_loop = &loop;
    loop.start();
    (void)loop.run(task, max_ticks > 0 ? max_ticks + 1 : 0);
    g_loop = nullptr;
  } else {
    run_lockstep(vehicle, lockstep_clock, can->native_handle(), wait, max_ticks);
  }

  const sim::Outcome& outcome = world->simulator.episode().outcome();
  const sim::PlantCounters& actuators = plant->counters();
  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object();
    write_outcome_fields(json, scenario, "erm-ecu", seed, outcome);
    json.field("test", sim::to_string(*test))
        .field("mode", realtime ? "realtime" : "lockstep")
        .field("vehicle_ticks", vehicle.ticks)
        .field("actuator_accepted", actuators.actuator_accepted)
        .field("actuator_rejected", actuators.actuator_rejected)
        .field("actuator_stale", actuators.actuator_stale)
        .field("actuator_held", actuators.actuator_held)
        .field("actuator_missing", actuators.actuator_missing)
        .field("send_failed", actuators.send_failed);
    json.key("trigger_tick");
    if (outcome.trigger_tick) json.value(static_cast<std::uint64_t>(*outcome.trigger_tick));
    else json.null();
    json.end_object();
    std::cout << "\n";
  } else {
    std::cout << "scenario " << scenario.id << " (" << scenario.name << ") at " << sim::target_speed_kmh(*test) << " km/h, "
              << (realtime ? "real time" : "lockstep") << " with erm-ecu on " << can_config.interface << ": "
              << sim::to_string(outcome.end) << (outcome.success() ? " (success)" : "") << " after " << vehicle.ticks
              << " ticks\n  actuator commands accepted " << actuators.actuator_accepted << ", rejected "
              << actuators.actuator_rejected << ", stale " << actuators.actuator_stale << ", held " << actuators.actuator_held
              << ", missing " << actuators.actuator_missing << "\n";
  }
  if (log)
    if (const std::string problem = log->finish(); !problem.empty()) throw cli::InputError(problem);  // exit 1, one line
  return 0;
}

}  // namespace erm::sim_tool
