// erm-sim ecu: the firmware node (runtime/ecu, the same Ecu as erm-ecu) and the simulated
// vehicle of one scenario (camera, policy ECU, test bench, actuators; sim/plant) in one
// process, on a loopback CAN bus and a frame mailbox. The node cannot tell these ports from
// SocketCAN and a real camera. It reads erm-ecu's configuration (file, then --set), takes the
// ULe of the scenario's place from the thresholds file, and streams the telemetry as it runs.
//
// Lockstep by default (a simulated clock: as fast as the CPU allows, reproducible); --realtime
// releases the same ticks on CLOCK_MONOTONIC every period. SIGINT, SIGTERM and SIGHUP end the
// run after the current tick, and everything recorded is written.

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/can_log/candump_log.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/posix_clock.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "hal/types/time.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/ecu/ecu_config.hpp"
#include "runtime/ecu/startup.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/summary_stats.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "runtime/host/telemetry_io/telemetry_writer.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/plant/vehicle_plant.hpp"
#include "sim/scenario/paper_test.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/tools/erm_sim/scenario_run.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace erm::sim_tool {
namespace {

executive::FixedRateLoop* g_loop = nullptr;
extern "C" void on_signal(int) {
  if (g_loop) g_loop->request_stop();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// What the run reports besides the stream: compute times and the response count.
struct TickSummary {
  std::vector<double> compute_ms;
  std::size_t responses = 0;
};

// One period of the in-process vehicle and the node: the plant publishes the current state
// (frame, policy command, trigger), the node ticks, the plant applies its command. The
// telemetry ring is drained every tick into the stream (this is the host's harness, not the
// firmware's tick: the stream buffers, and flushes every TelemetryStream::kChunkRecords).
class InProcessVehicle final : public executive::PeriodicTask {
 public:
  InProcessVehicle(sim::VehiclePlant& plant, drivers::FrameMailbox& camera, ecu::Ecu& node, const hal::Clock& clock,
                   executive::FixedRateLoop& loop, executive::TelemetryStream* stream, std::size_t max_ticks)
      : plant_(plant), camera_(camera), node_(node), clock_(clock), loop_(loop), stream_(stream) {
    summary_.compute_ms.reserve(max_ticks + executive::Supervisor::kTelemetryCapacity);
  }
  void run(const executive::TickTiming&) noexcept override {
    camera_.publish(plant_.capture(clock_.now()));
    plant_.send_messages();
    node_.run({});
    executive::TickOutput record;
    while (node_.supervisor().telemetry().try_pop(record)) {
      summary_.compute_ms.push_back(record.compute_us / 1000.0);
      summary_.responses += record.response_step == 1 ? 1 : 0;
      if (stream_) stream_->append(record);
    }
    (void)plant_.advance(clock_.now());
    if (plant_.done()) loop_.request_stop();
  }
  const TickSummary& summary() const { return summary_; }

 private:
  sim::VehiclePlant& plant_;
  drivers::FrameMailbox& camera_;
  ecu::Ecu& node_;
  const hal::Clock& clock_;
  executive::FixedRateLoop& loop_;
  executive::TelemetryStream* stream_;
  TickSummary summary_;
};

// The output files, opened before the run so that a bad path fails in a moment, not after it.
// The telemetry streams into OUT.partial and is renamed at the end; the transitions (a bounded
// ring) are written at the end.
struct Outputs {
  std::optional<executive::TelemetryStream> telemetry;
  std::optional<cli::AtomicOutput> transitions;
};

// The file a path names, for telling two output options apart: through symbolic links and "..",
// also when it does not exist yet.
std::filesystem::path resolved(const std::string& path) {
  std::error_code ec;
  auto p = std::filesystem::weakly_canonical(path, ec);
  return ec ? std::filesystem::absolute(path).lexically_normal() : p;
}

void open_outputs(Outputs& outputs, const cli::Args& args) {
  // Two outputs in one file: one of them would be lost.
  const char* names[] = {"telemetry", "transitions", "log"};
  for (std::size_t i = 0; i < std::size(names); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (args.given(names[i]) && args.given(names[j]) && resolved(args.get(names[i])) == resolved(args.get(names[j])))
        throw cli::UsageError(std::string("--") + names[i] + ": the same file as --" + names[j] + " (" + cli::quote(args.get(names[i])) + ")");
  if (args.given("telemetry")) outputs.telemetry.emplace(args.get("telemetry"));
  if (args.given("transitions")) outputs.transitions.emplace(args.get("transitions"));
}

}  // namespace

int ecu_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim ecu",
                 "The firmware node (erm-ecu's: camera -> VAE -> e_t -> detector -> responder or policy ->\n"
                 "actuator command) and one scenario of the simulated vehicle in one process, on a loopback\n"
                 "CAN bus. Lockstep unless --realtime. Configuration: erm-ecu's `name = value` file, then\n"
                 "--set; --print-config lists every parameter with its range. The model may be the int8\n"
                 "VAE (.ermq, as the firmware runs it) or the float VAE (.safetensors).");
  args.option("config", "FILE", "configuration file (name = value lines); several merge in order")
      .option("set", "NAME=VALUE,...", "parameters over the file's, comma-separated; may be given more than once")
      .flag("print-config", "print the parameter table with the values in effect, and exit")
      .option("scenario", "N|FILE", "scenario number (sim/scenarios) or file", "1")
      .option("speed", "KMH", "20: Test 1, the detector triggers; 30: Test 2, the test bench triggers at the scenario's distance", "20")
      .option("seed", "S", "seed of the scenario draw", "1")
      .option("replication", "R", "which replication of the draw", "0")
      .option("thresholds", "FILE", "ULe of the scenario's location for the configured detector (ule_product for the\n"
                                    "product default, ule for the paper's rule), unless detector.ule is set",
              "runtime/models/vae.thresholds.json")
      .option("ticks", "N", "stop after N ticks (0: when the episode ends)", "0")
      .flag("realtime", "release ticks on CLOCK_MONOTONIC every loop.period_ms (else lockstep)")
      .option("telemetry", "OUT", "every tick's record: .csv or .json, streamed into OUT.partial while running")
      .option("transitions", "OUT", "the supervisor's transitions: .csv or .json")
      .option("log", "FILE", "the node's frames (sent and received) in candump's log format, interface 'loopback'")
      .flag("json", "print the run's summary as JSON");
  args.repeatable("config").repeatable("set");
  if (!args.parse(argc, argv, 2)) return 0;

  ecu::EcuConfig config;
  // The firmware's configuration reports a problem as a value; here it ends the tool (exit 1).
  const auto check = [](const std::string& problem) {
    if (!problem.empty()) throw std::runtime_error(problem);
  };
  // Several --config files merge in order, then the --set lists; a name twice among the files,
  // or among the lists, is refused (a --set may override a file).
  ecu::SeenNames in_files, in_sets;
  for (const std::string& file : args.get_all("config")) check(ecu::apply_config_file(config, file, &in_files));
  for (const std::string& list : args.get_all("set")) check(ecu::apply_assignments(config, list, "--set", &in_sets));
  const auto test = sim::test_at_speed_kmh(args.get_double("speed"));
  if (!test) throw cli::UsageError("--speed: must be 20 (Test 1) or 30 (Test 2), got " + cli::quote(args.get("speed")));
  const double speed_kmh = sim::target_speed_kmh(*test);
  const bool manual = sim::manual_trigger(*test);
  const sim::Scenario scenario = sim::load_scenario(scenario_path(args.get("scenario")));
  if (manual && !(config.supervisor.detector.ule > 0.0)) config.supervisor.detector.ule = detection::kUleNeverFires;
  // The simulated vehicle steps one hal::kTickPeriod per tick: another loop period would
  // decouple it from the clock.
  if (config.period_ms != hal::kTickPeriod_ms)
    throw cli::UsageError("loop.period_ms: the simulated vehicle steps " + std::to_string(hal::kTickPeriod_ms) +
                          " ms per tick, got " + std::to_string(config.period_ms));
  // The thresholds file holds ULe for the paper's rule and the product default only; another
  // detector's must be set (validate() says so).
  if (const std::string key = sim::ule_key_for(config.supervisor); !(config.supervisor.detector.ule > 0.0) && !key.empty())
    config.supervisor.detector.ule = sim::read_threshold(args.get("thresholds"), scenario.location, key);
  if (args.given("print-config")) {
    std::cout << ecu::describe_parameters(config);
    return 0;
  }
  check(ecu::validate(config));
  Outputs outputs;
  open_outputs(outputs, args);
  ecu::apply_rt_setup(config, "erm-sim ecu");

  // Start-up: everything allocated here, nothing per tick.
  const auto model = model_io::load_observation_model(config.model_path);
  const auto responder = cli::value_or_throw(ecu::make_configured_responder(config));

  const auto replication = static_cast<std::uint32_t>(args.get_int("replication", 0, 1'000'000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  auto world = std::make_unique<sim::ScenarioWorld>(scenario, seed, replication, speed_kmh);
  drivers::SimulatedClock lockstep_clock;
  drivers::PosixClock posix_clock;
  hal::Clock& clock = args.given("realtime") ? static_cast<hal::Clock&>(posix_clock) : lockstep_clock;
  drivers::LoopbackCanBus bus(clock);
  std::unique_ptr<drivers::CandumpLog> log;
  if (args.given("log")) log = cli::value_or_throw(drivers::CandumpLog::open(args.get("log"), "loopback"));
  std::optional<drivers::LoggedCanPort> logged;
  if (log) logged.emplace(bus.node_a(), clock, *log);
  auto camera = std::make_unique<drivers::FrameMailbox>();
  auto plant = std::make_unique<sim::VehiclePlant>(*world, bus.node_b(), manual ? scenario.manual_trigger_distance_m : -1.0);
  auto node = std::make_unique<ecu::Ecu>(*model, *responder, *camera, logged ? static_cast<hal::CanPort&>(*logged) : bus.node_a(),
                                         clock, &posix_clock);
  if (node->configure(config.supervisor) != base::Status::ok) throw cli::InputError("supervisor: configuration refused");

  executive::FixedRateLoop loop(clock, std::chrono::milliseconds(config.period_ms));
  const auto max_ticks = static_cast<std::uint64_t>(args.get_int("ticks", 0, 10'000'000));
  const auto episode_ticks = static_cast<std::size_t>(world->simulator.episode().duration_s() / sim::kControlPeriod_s) + 1;
  InProcessVehicle task(*plant, *camera, *node, clock, loop, outputs.telemetry ? &*outputs.telemetry : nullptr,
                        max_ticks > 0 ? max_ticks : episode_ticks);
  g_loop = &loop;
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal, on_signal);
  loop.start();
  loop.run(task, max_ticks);
  g_loop = nullptr;

  // Report.
  const sim::Outcome& outcome = world->simulator.episode().outcome();
  const cli::Summary compute = cli::summarize(task.summary().compute_ms);
  const std::size_t responses = task.summary().responses;
  const auto& ports = node->counters();
  const auto& actuators = plant->counters();
  if (outputs.telemetry) outputs.telemetry->finish();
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
        .field("test", sim::to_string(*test))
        .field("speed_kmh", speed_kmh)
        .field("responder", config.responder)
        .field("ule", config.supervisor.detector.ule)
        .field("mode", args.given("realtime") ? "realtime" : "lockstep")
        .field("end", end)
        .field("success", outcome.success())
        .field("ticks", loop.stats().ticks)
        .field("responses", static_cast<std::uint64_t>(responses));
    json.key("trigger_centre_m");
    if (outcome.at_trigger) json.value(outcome.at_trigger->centre_m);
    else json.null();
    json.key("trigger_bumper_gap_m");
    if (outcome.at_trigger) json.value(outcome.at_trigger->bumper_gap_m);
    else json.null();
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
  if (log) check(log->finish());  // the log whole, or one line naming it (exit 1)
  return 0;
}

}  // namespace erm::sim_tool
