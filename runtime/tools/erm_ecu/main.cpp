// erm-ecu: the firmware binary. It reads and validates its configuration, loads the VAE, sets
// up real time (each step reported, none fatal), and runs the 20 Hz loop of the firmware node
// (runtime/ecu) on its ports.
//
// The ports here are the in-process ones: the simulated vehicle of one scenario (camera,
// policy ECU, test bench, actuators; sim/plant) on a loopback CAN bus and a frame mailbox.
// The node cannot tell them from SocketCAN and a real camera; only this file chooses.
//
// Lockstep by default (a simulated clock: as fast as the CPU allows, reproducible); --realtime
// releases the same ticks on CLOCK_MONOTONIC every period.

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "algorithms/bo/responder_factory.hpp"
#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/posix_clock.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "drivers/rt/rt_setup.hpp"
#include "runtime/cli/args.hpp"
#include "runtime/cli/atomic_output.hpp"
#include "runtime/cli/input_file.hpp"
#include "runtime/cli/json_writer.hpp"
#include "runtime/cli/message_text.hpp"
#include "runtime/cli/number_file.hpp"
#include "runtime/cli/summary_stats.hpp"
#include "runtime/cli/tool_main.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/ecu/ecu_config.hpp"
#include "runtime/ecu/observation_loader.hpp"
#include "runtime/executive/telemetry_io/telemetry_writer.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/plant/vehicle_plant.hpp"

namespace erm {
namespace {

executive::FixedRateLoop* g_loop = nullptr;
extern "C" void on_signal(int) { if (g_loop) g_loop->request_stop(); }

std::string scenario_path(const std::string& text) {
  const bool number = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  return number ? "sim/scenarios/scenario_" + text + ".json" : text;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// One period of the in-process vehicle and the node: the plant publishes the current state
// (frame, policy command, trigger), the node ticks, the plant applies its command. The
// telemetry is drained every tick into a buffer reserved for the whole run.
class InProcessVehicle final : public executive::PeriodicTask {
 public:
  InProcessVehicle(sim::VehiclePlant& plant, drivers::FrameMailbox& camera, ecu::Ecu& node, const hal::Clock& clock,
                   executive::FixedRateLoop& loop, std::size_t max_ticks)
      : plant_(plant), camera_(camera), node_(node), clock_(clock), loop_(loop) {
    telemetry_.reserve(max_ticks + executive::Supervisor::kTelemetryCapacity);
  }
  void run(const executive::TickTiming&) noexcept override {
    plant_.publish(clock_.now());
    camera_.publish(plant_.frame());
    node_.run({});
    executive::TickOutput record;
    while (node_.supervisor().telemetry().try_pop(record)) telemetry_.push_back(record);
    (void)plant_.advance();
    if (plant_.done()) loop_.request_stop();
  }
  const std::vector<executive::TickOutput>& telemetry() const { return telemetry_; }

 private:
  sim::VehiclePlant& plant_;
  drivers::FrameMailbox& camera_;
  ecu::Ecu& node_;
  const hal::Clock& clock_;
  executive::FixedRateLoop& loop_;
  std::vector<executive::TickOutput> telemetry_;
};

// The configuration from the file and --set. The file is read here, not by
// ecu::apply_config_file, so that a directory or an endless file (/dev/zero) is refused by name
// and a byte-order mark some editors write is skipped (else the first name reads
// "\u{feff}detector.ule"). --set refuses a name given twice, as the file does.
void apply_sources(ecu::EcuConfig& config, const cli::Args& args) {
  if (args.given("config")) {
    const std::string path = args.get("config");
    const std::string text = cli::read_file_text(path, cli::kMaxConfigFileBytes, "a configuration file");
    ecu::apply_config_text(config, cli::without_bom(text), path);
  }
  if (!args.given("set")) return;
  std::set<std::string> seen;
  for (const auto& item : cli::split_list(args.get("set"))) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw cli::UsageError("--set: expected NAME=VALUE, got " + cli::quote(item));
    const std::string name = item.substr(0, eq);
    if (!seen.insert(name).second) throw ecu::ConfigError("--set: " + cli::echo(name) + ": given twice");
    ecu::set_parameter(config, name, item.substr(eq + 1), "--set");
  }
}

// The output files, opened before the run so that a bad path fails in a moment, not after it;
// written and committed (renamed into place) at the end.
struct Outputs {
  std::optional<cli::AtomicOutput> telemetry, transitions;
};

void open_outputs(Outputs& outputs, const cli::Args& args) {
  if (args.given("telemetry") && args.given("transitions")) {
    std::error_code ec;
    const auto a = std::filesystem::weakly_canonical(args.get("telemetry"), ec);
    const auto b = std::filesystem::weakly_canonical(args.get("transitions"), ec);
    if (a == b) throw cli::UsageError("--transitions: the same file as --telemetry (" + cli::quote(args.get("transitions")) + ")");
  }
  if (args.given("telemetry")) outputs.telemetry.emplace(args.get("telemetry"));
  if (args.given("transitions")) outputs.transitions.emplace(args.get("transitions"));
}

void report_rt_setup(const ecu::EcuConfig& config) {
  drivers::RtSetupConfig rt;
  rt.lock_memory = config.lock_memory;
  rt.prefault_stack_bytes = config.prefault_stack_kib * 1024;
  rt.fifo_priority = config.fifo_priority;
  rt.cpu = config.cpu;
  for (const auto& entry : drivers::apply_rt_setup(rt)) {
    std::cerr << "erm-ecu: rt " << drivers::to_string(entry.step) << ": " << drivers::to_string(entry.outcome);
    if (entry.outcome != drivers::RtOutcome::done) std::cerr << " (" << drivers::error_text(entry) << "); running without it";
    std::cerr << "\n";
  }
}

int run(int argc, char** argv) {
  cli::Args args("erm-ecu",
                 "The firmware: the 20 Hz supervisor (camera -> VAE -> e_t -> detector -> responder or\n"
                 "policy -> actuator command) on in-process ports: one scenario of the simulated vehicle on\n"
                 "a loopback CAN bus. Lockstep unless --realtime. Configuration: a `name = value` file,\n"
                 "then --set; --print-config lists every parameter with its range.");
  args.option("config", "FILE", "configuration file (name = value lines)")
      .option("set", "NAME=VALUE,...", "parameters over the file's, comma-separated")
      .flag("print-config", "print the parameter table with the values in effect, and exit")
      .option("scenario", "N|FILE", "scenario number (sim/scenarios) or file", "1")
      .option("speed", "KMH", "20: the detector triggers; 30: the test bench triggers at the scenario's distance", "20")
      .option("seed", "S", "seed of the scenario draw", "1")
      .option("replication", "R", "which replication of the draw", "0")
      .option("thresholds", "FILE", "ULe of the scenario's location, unless detector.ule is set",
              "runtime/models/vae.thresholds.json")
      .option("ticks", "N", "stop after N ticks (0: when the episode ends)", "0")
      .flag("realtime", "release ticks on CLOCK_MONOTONIC every loop.period_ms (else lockstep)")
      .option("telemetry", "OUT", "every tick's record: .csv or .json")
      .option("transitions", "OUT", "the supervisor's transitions: .csv or .json")
      .flag("json", "print the run's summary as JSON");
  if (!args.parse(argc, argv)) return 0;

  ecu::EcuConfig config;
  apply_sources(config, args);
  const double speed_kmh = args.get_double("speed");
  if (speed_kmh != 20.0 && speed_kmh != 30.0) throw cli::UsageError("--speed: must be 20 or 30, got " + cli::quote(args.get("speed")));
  const sim::Scenario scenario = sim::load_scenario(scenario_path(args.get("scenario")));
  const bool manual = speed_kmh == 30.0;
  if (manual && !(config.supervisor.detector.ule > 0.0)) config.supervisor.detector.ule = 1e12;  // the detector never fires
  if (!(config.supervisor.detector.ule > 0.0))
    config.supervisor.detector.ule = sim::read_threshold(args.get("thresholds"), scenario.location);
  if (args.given("print-config")) {
    std::cout << ecu::describe_parameters(config);
    return 0;
  }
  ecu::validate(config);
  Outputs outputs;
  open_outputs(outputs, args);
  report_rt_setup(config);

  // Start-up: everything allocated here, nothing per tick.
  const auto model = ecu::load_observation_model(config.model_path);
  bo::ResponderConfig responder_config = config.bo;
  responder_config.response_steps = config.supervisor.response_steps;
  const auto responder = bo::make_responder(config.responder, config.responder_seed, responder_config);
  if (!responder) throw cli::InputError("response.responder: cannot make '" + config.responder + "'");

  const auto replication = static_cast<std::uint32_t>(args.get_int("replication", 0, 1'000'000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  auto world = std::make_unique<sim::ScenarioWorld>(scenario, seed, replication, speed_kmh);
  drivers::SimulatedClock lockstep_clock;
  drivers::PosixClock posix_clock;
  hal::Clock& clock = args.given("realtime") ? static_cast<hal::Clock&>(posix_clock) : lockstep_clock;
  drivers::LoopbackCanBus bus(clock);
  auto camera = std::make_unique<drivers::FrameMailbox>();
  auto plant = std::make_unique<sim::VehiclePlant>(*world, bus.node_b(), manual ? scenario.manual_trigger_distance_m : -1.0);
  auto node = std::make_unique<ecu::Ecu>(*model, *responder, *camera, bus.node_a(), clock, &posix_clock);
  if (node->configure(config.supervisor) != base::Status::ok) throw cli::InputError("supervisor: configuration refused");

  executive::FixedRateLoop loop(clock, std::chrono::milliseconds(config.period_ms));
  const auto max_ticks = static_cast<std::uint64_t>(args.get_int("ticks", 0, 10'000'000));
  const auto episode_ticks = static_cast<std::size_t>(world->simulator.episode().duration_s() * 20.0) + 1;
  InProcessVehicle task(*plant, *camera, *node, clock, loop, max_ticks > 0 ? max_ticks : episode_ticks);
  g_loop = &loop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  loop.start();
  loop.run(task, max_ticks);
  g_loop = nullptr;

  // Report.
  const sim::Outcome& outcome = world->simulator.episode().outcome();
  std::vector<double> compute_ms;
  for (const auto& r : task.telemetry()) compute_ms.push_back(r.compute_us / 1000.0);
  const cli::Summary compute = cli::summarize(compute_ms);
  const auto& ports = node->counters();
  const auto& actuators = plant->counters();
  std::size_t responses = 0;
  for (const auto& r : task.telemetry()) responses += r.response_step == 1 ? 1 : 0;

  if (auto& out = outputs.telemetry) {
    if (ends_with(out->path(), ".json")) {
      cli::JsonWriter json(*out);
      executive::write_telemetry_json(json, task.telemetry());
    } else {
      executive::write_telemetry_csv(*out, task.telemetry());
    }
    out->commit();
  }
  if (auto& out = outputs.transitions) {
    if (ends_with(out->path(), ".json")) {
      cli::JsonWriter json(*out);
      executive::write_transitions_json(json, node->supervisor().transitions());
    } else {
      executive::write_transitions_csv(*out, node->supervisor().transitions());
    }
    out->commit();
  }

  const std::string end = outcome.end == sim::EndReason::running ? "running" : sim::to_string(outcome.end);
  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object()
        .field("scenario", scenario.id)
        .field("speed_kmh", speed_kmh)
        .field("responder", config.responder)
        .field("ule", config.supervisor.detector.ule)
        .field("mode", args.given("realtime") ? "realtime" : "lockstep")
        .field("end", end)
        .field("success", outcome.success())
        .field("ticks", loop.stats().ticks)
        .field("responses", static_cast<std::uint64_t>(responses));
    json.key("trigger_centre_m");
    if (outcome.at_trigger) json.value(outcome.at_trigger->centre_m); else json.null();
    json.key("trigger_bumper_gap_m");
    if (outcome.at_trigger) json.value(outcome.at_trigger->bumper_gap_m); else json.null();
    json.field("overruns", loop.stats().overruns)
        .field("missed_periods", loop.stats().missed_periods)
        .field("tick_ms_p50", compute.median)
        .field("tick_ms_p99", compute.p99)
        .field("tick_ms_max", compute.max)
        .field("policy_accepted", ports.policy_accepted)
        .field("rejected_frames", ports.rejected_format + ports.rejected_counter)
        .field("actuator_accepted", actuators.actuator_accepted)
        .field("actuator_rejected", actuators.actuator_rejected)
        .field("actuator_missing", actuators.actuator_missing)
        .field("transitions", static_cast<std::uint64_t>(node->supervisor().transitions().size()))
        .end_object();
  } else {
    std::cout << "scenario " << scenario.id << " (" << scenario.name << ") at " << speed_kmh << " km/h, responder "
              << config.responder << ", ULe " << config.supervisor.detector.ule << ": " << end
              << (outcome.success() ? " (success)" : "") << " after " << loop.stats().ticks << " ticks";
    if (outcome.collision) std::cout << ", collision with " << sim::to_string(outcome.collision->with);
    std::cout << "\n  responses " << responses;
    if (outcome.at_trigger)
      std::cout << ", first at " << outcome.at_trigger->centre_m << " m centre to centre (" << outcome.at_trigger->bumper_gap_m
                << " m bumper gap)";
    std::cout << "\n  tick compute ms: median " << compute.median << ", p99 " << compute.p99 << ", max " << compute.max
              << "; overruns " << loop.stats().overruns << ", missed periods " << loop.stats().missed_periods
              << "\n  CAN: policy commands accepted " << ports.policy_accepted << ", rejected "
              << ports.rejected_format + ports.rejected_counter << "; actuator commands accepted "
              << actuators.actuator_accepted << ", rejected " << actuators.actuator_rejected << ", missing "
              << actuators.actuator_missing << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace erm

int main(int argc, char** argv) {
  return erm::cli::run_tool("erm-ecu", [&] { return erm::run(argc, argv); });
}
