// erm-ecu: the firmware binary. It reads and validates its configuration, loads the int8 VAE,
// makes the responder, sets up real time (each step reported, none fatal), opens the vehicle's
// ports -- a SocketCAN interface and the shared-memory camera -- and runs the firmware node
// (runtime/ecu) on them: at 20 Hz on CLOCK_MONOTONIC, or in lockstep with a simulated vehicle
// in another process (runtime/ecu/lockstep.hpp; erm-sim serve).
//
// It links no host or simulator code (CMake checks it: toolchain/cmake/ErmFirmwareCheck.cmake),
// so its command line is parsed here, by hand, and its summary written with printf.

#include <poll.h>

#include <array>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/camera/shm_frame_channel.hpp"
#include "drivers/can_log/candump_log.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/posix_clock.hpp"
#include "drivers/rt/rt_setup.hpp"
#include "drivers/socketcan/socketcan_port.hpp"
#include "hal/base/message_text.hpp"
#include "runtime/codec/messages.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/ecu/ecu_config.hpp"
#include "runtime/ecu/latency_histogram.hpp"
#include "runtime/ecu/lockstep.hpp"
#include "runtime/ecu/observation_loader.hpp"
#include "runtime/ecu/startup.hpp"
#include "runtime/executive/fixed_rate_loop.hpp"

namespace erm {
namespace {

constexpr const char* kUsage =
    "usage: erm-ecu [--config FILE] [--set NAME=VALUE,...] --can IFACE --camera shm:NAME\n"
    "               [--lockstep] [--ticks N] [--log FILE] [--json]\n"
    "       erm-ecu [--config FILE] [--set NAME=VALUE,...] (--check [--json] | --print-config)\n"
    "\n"
    "The firmware: the 20 Hz supervisor (camera -> int8 VAE -> e_t -> detector -> responder or\n"
    "policy -> actuator command) on a SocketCAN interface and the shared-memory camera.\n"
    "Configuration: a `name = value` file, then --set.\n"
    "\n"
    "  --config FILE        configuration file (name = value lines; runtime/ecu/erm-ecu.conf);\n"
    "                       several merge in order, a name in two of them refused\n"
    "  --set NAME=VALUE,... parameters over the files', comma-separated; may be repeated, a name\n"
    "                       in two lists refused\n"
    "  --print-config       print the parameter table with the values in effect, and exit\n"
    "  --check              the whole start-up (configuration, model, responder, supervisor) on\n"
    "                       unconnected ports; report (with --json: the heap each step took) and exit\n"
    "  --can IFACE          the CAN interface (can0; vcan0 beside erm-sim serve)\n"
    "  --camera shm:NAME    the shared-memory camera channel (erm-sim serve writes it)\n"
    "  --lockstep           tick when the vehicle's tick is complete, on its time line (the\n"
    "                       handshake with erm-sim serve); ends 2 s after the vehicle's last tick\n"
    "  --ticks N            stop after N ticks (default: until SIGINT, SIGTERM or SIGHUP)\n"
    "  --camera-wait S      seconds to wait at start-up for the camera channel to appear (default 10)\n"
    "  --log FILE           every frame the node sends and receives, in candump's log format\n"
    "                       (written to FILE.partial, renamed at the end; a write error fails the run)\n"
    "  --json               the run's summary as JSON on stdout\n"
    "  --help               this text\n"
    "\n"
    "Start erm-ecu first, then erm-sim serve once erm-ecu says it is listening: it waits up to\n"
    "--camera-wait s for the camera channel, and in lockstep the vehicle's first tick must reach it.\n";

constexpr long long kCameraWait_s = 10;  // start-up: the camera channel appears (--camera-wait)

struct Options {
  // --config and --set may be given more than once: files merge in order, then the --set
  // lists; a name in two files, or in two --set lists, is refused as within one.
  static constexpr int kMaxRepeats = 16;
  std::array<const char*, kMaxRepeats> configs{};
  std::array<const char*, kMaxRepeats> sets{};
  int config_count = 0, set_count = 0;
  const char* can = nullptr;
  const char* camera = nullptr;
  const char* log = nullptr;
  long long ticks = 0;
  long long camera_wait_s = kCameraWait_s;
  bool print_config = false;
  bool check = false;
  bool lockstep = false;
  bool json = false;
};

// Exit statuses as the host tools': 2 for usage, 1 for everything else.
constexpr int kUsageError = 2;
constexpr int kFailure = 1;
constexpr int kIdleExit_ms = 2000;         // lockstep: the vehicle has gone
constexpr int kFirstTickWait_ms = 60'000;  // lockstep: the vehicle's first tick (a slow start-up, a VM)
constexpr int kPollSlice_ms = 100;

volatile std::sig_atomic_t g_stop = 0;
executive::FixedRateLoop* g_loop = nullptr;
extern "C" void on_signal(int) {
  g_stop = 1;
  if (g_loop) g_loop->request_stop();
}

int usage_error(const char* what, const char* value) {
  std::fprintf(stderr, "erm-ecu: %s%s%s (erm-ecu --help)\n", what, value ? " " : "", value ? value : "");
  return kUsageError;
}

// 0 when parsed, -1 after --help, else the exit status of the error.
int parse(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool takes_value = arg == "--config" || arg == "--set" || arg == "--can" || arg == "--camera" ||
                             arg == "--log" || arg == "--ticks" || arg == "--camera-wait";
    if (takes_value && i + 1 >= argc) return usage_error("missing value after", argv[i]);
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return -1;
    }
    if (arg == "--config" || arg == "--set") {
      const bool config = arg == "--config";
      int& count = config ? options.config_count : options.set_count;
      if (count == Options::kMaxRepeats) return usage_error(config ? "--config: more than 16 files" : "--set: more than 16 lists", nullptr);
      (config ? options.configs : options.sets)[static_cast<std::size_t>(count++)] = argv[++i];
    } else if (arg == "--can") options.can = argv[++i];
    else if (arg == "--camera") options.camera = argv[++i];
    else if (arg == "--log") options.log = argv[++i];
    else if (arg == "--ticks" || arg == "--camera-wait") {
      // from_chars: no sign, no spaces, and an overflow is an error, not LLONG_MAX.
      const bool ticks = arg == "--ticks";
      long long& value = ticks ? options.ticks : options.camera_wait_s;
      const char* text = argv[++i];
      const char* end = text + std::strlen(text);
      const auto [stop, ec] = std::from_chars(text, end, value);
      if (ec != std::errc() || stop != end || value < 0 || (!ticks && value > 3600))
        return usage_error(ticks ? "--ticks: not a count:" : "--camera-wait: not a number of seconds in [0, 3600]:", text);
    } else if (arg == "--print-config") options.print_config = true;
    else if (arg == "--check") options.check = true;
    else if (arg == "--lockstep") options.lockstep = true;
    else if (arg == "--json") options.json = true;
    else return usage_error("unknown option", argv[i]);
  }
  return 0;
}

// The camera channel, waited for at start-up while it is not there yet (the camera may come up
// after the ECU); a channel that is refused (a FIFO, another user's) fails at once.
base::Expected<std::unique_ptr<drivers::ShmFrameReader>> open_camera(std::string_view name, long long wait_s) {
  for (long long waited_ms = 0;; waited_ms += kPollSlice_ms) {
    bool not_yet = false;
    auto reader = drivers::ShmFrameReader::open(name, &not_yet);
    if (reader.ok() || !not_yet || waited_ms >= 1000 * wait_s || g_stop) return reader;
    ::poll(nullptr, 0, kPollSlice_ms);
  }
}

// The real-time task: the node's tick, then the capture-to-bus latency of the frame it used
// (its capture time to the return of the send, on the same CLOCK_MONOTONIC).
class RealTimeTask final : public executive::PeriodicTask {
 public:
  RealTimeTask(ecu::Ecu& node, const hal::Clock& clock, ecu::LatencyHistogram& latency) noexcept
      : node_(node), clock_(clock), latency_(latency) {}
  void run(const executive::TickTiming& timing) noexcept override {
    node_.run(timing);
    if (const hal::Image* frame = node_.frame()) latency_.add(clock_.now() - frame->timestamp);
  }

 private:
  ecu::Ecu& node_;
  const hal::Clock& clock_;
  ecu::LatencyHistogram& latency_;
};

// Lockstep: tick whenever the vehicle's tick is complete; wait on the socket in between. The run
// ends kIdleExit_ms after the vehicle's last tick (it has finished), or finds no vehicle when
// the first tick does not come within kFirstTickWait_ms.
std::uint64_t run_lockstep(ecu::LockstepPorts& ports, ecu::Ecu& node, int socket, long long max_ticks, bool& no_vehicle) {
  std::uint64_t ticks = 0;
  int idle_ms = 0;
  while (!g_stop && (max_ticks == 0 || ticks < static_cast<std::uint64_t>(max_ticks))) {
    if (ports.poll() == ecu::LockstepPoll::ready) {
      (void)node.tick();
      ++ticks;
      idle_ms = 0;
      continue;
    }
    pollfd fd{socket, POLLIN, 0};
    if (::poll(&fd, 1, kPollSlice_ms) != 0) continue;
    idle_ms += kPollSlice_ms;
    if (idle_ms >= (ticks == 0 ? kFirstTickWait_ms : kIdleExit_ms)) break;
  }
  no_vehicle = ticks == 0 && !g_stop;
  return ticks;
}

double ms(hal::Duration d) { return hal::to_milliseconds(d); }

void print_summary(const Options& options, std::uint64_t ticks, const ecu::Ecu& node, const executive::LoopStats* loop,
                   const ecu::LatencyHistogram& latency, const ecu::LockstepPorts* lockstep,
                   const drivers::SocketCanPort& can, const drivers::ShmFrameReader& camera, const drivers::CandumpLog* log) {
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };  // for %llu
  const ecu::PortCounters& c = node.counters();
  const hal::CanErrorState bus = can.error_state();
  const char* bus_state = bus.bus_state == hal::CanBusState::bus_off         ? "bus_off"
                          : bus.bus_state == hal::CanBusState::error_passive ? "error_passive"
                                                                             : "error_active";
  const unsigned long long overruns = loop ? loop->overruns : 0;
  if (!options.json) {
    std::printf("erm-ecu: %s on %s and %s: %llu ticks; policy commands accepted %llu, frames refused %llu; actuator commands sent %llu, failed %llu\n",
                options.lockstep ? "lockstep" : "real time", options.can, options.camera, u(ticks),
                u(c.policy_accepted), u(c.rejected_format + c.rejected_counter),
                u(c.actuator_sent), u(c.actuator_send_failed));
    if (!options.lockstep)
      std::printf("  capture to bus: median %.3f ms, p99 %.3f ms, max %.3f ms over %llu ticks; deadline misses %llu\n",
                  ms(latency.quantile(0.5)), ms(latency.quantile(0.99)), ms(latency.max()),
                  u(latency.count()), overruns);
    return;
  }
  std::printf("{\"mode\": \"%s\", \"can\": \"%s\", \"camera\": \"%s\", \"ticks\": %llu,\n", options.lockstep ? "lockstep" : "realtime",
              options.can, options.camera, u(ticks));
  // camera_reattachments: new channels under the camera's name followed to (a camera restarted).
  std::printf(" \"frames_received\": %llu, \"camera_faults\": %llu, \"camera_reattachments\": %llu, \"policy_accepted\": %llu, \"status_accepted\": %llu, \"trigger_accepted\": %llu,\n",
              u(c.frames_received), u(c.camera_faults), u(camera.reattachments()),
              u(c.policy_accepted), u(c.status_accepted),
              u(c.trigger_accepted));
  std::printf(" \"rejected_format\": %llu, \"rejected_by_reason\": {", u(c.rejected_format));
  for (std::size_t r = 1; r < codec::kDecodeErrorCount; ++r)  // 0 is "none"
    std::printf("%s\"%s\": %llu", r > 1 ? ", " : "", codec::to_string(static_cast<codec::DecodeError>(r)),
                u(c.rejected_by_reason[r]));
  std::printf("},\n \"rejected_counter\": %llu, \"counter_repeated\": %llu, \"counter_out_of_sequence\": %llu, \"counter_gaps\": %llu,\n",
              u(c.rejected_counter), u(c.counter_repeated),
              u(c.counter_out_of_sequence), u(c.counter_gaps));
  std::printf(" \"id_conflicts\": %llu, \"foreign_frames\": %llu, \"bus_faults\": %llu,\n", u(c.id_conflicts),
              u(c.foreign_frames), u(c.bus_faults));
  std::printf(" \"actuator_sent\": %llu, \"actuator_send_failed\": %llu, \"status_sent\": %llu, \"status_send_failed\": %llu,\n",
              u(c.actuator_sent), u(c.actuator_send_failed),
              u(c.status_sent), u(c.status_send_failed));
  std::printf(" \"bus_state\": \"%s\", \"tx_errors\": %u, \"rx_overruns\": %u, \"deadline_misses\": %llu,\n", bus_state, bus.tx_errors,
              bus.rx_overruns, overruns);
  std::printf(" \"latency_ms\": {\"samples\": %llu, \"median\": %.4f, \"p99\": %.4f, \"max\": %.4f},\n",
              u(latency.count()), ms(latency.quantile(0.5)), ms(latency.quantile(0.99)), ms(latency.max()));
  std::printf(" \"lockstep_frames_missing\": %llu, \"lockstep_frames_dropped\": %llu, \"log_lines\": %llu, \"log_dropped\": %llu}\n",
              u(lockstep ? lockstep->counters().frames_missing : 0),
              u(lockstep ? lockstep->counters().frames_dropped : 0),
              u(log ? log->written() : 0), u(log ? log->dropped() + log->unwritten() : 0));
}

// The heap taken by each start-up step (bytes): the firmware's arenas by owner.
struct StartupMemory {
  std::size_t model = 0;      // the int8 VAE: weights, requantisation tables, activation buffers
  std::size_t responder = 0;  // the responder (GP-UCB: its GP, candidate sets, fit workspace)
  std::size_t ports = 0;      // --check's in-process bus and camera (erm-ecu proper: the socket's, the shm mapping's)
  std::size_t node = 0;       // ecu::Ecu: the supervisor (detector window, telemetry and transition rings), the frame
  std::size_t total = 0;      // everything in use after start-up, the C++ runtime's own included
};

// `text` as a JSON string: quotes, backslashes and control characters escaped.
std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + '"';
}

void print_check(const Options& options, const ecu::EcuConfig& config, const StartupMemory& memory) {
  using u = unsigned long long;
  if (!options.json) {
    std::printf("erm-ecu: start-up complete: model %s (int8), responder %s, ULe %g, period %lld ms, heap %llu bytes\n",
                config.model_path.c_str(), config.responder.c_str(), config.supervisor.detector.ule,
                static_cast<long long>(config.period_ms), u(memory.total));
    return;
  }
  std::printf("{\"startup\": \"complete\", \"model_path\": %s, \"responder\": %s, \"ule\": %.17g, \"period_ms\": %lld,\n",
              json_string(config.model_path).c_str(), json_string(config.responder).c_str(), config.supervisor.detector.ule,
              static_cast<long long>(config.period_ms));
  std::printf(" \"heap_model_bytes\": %llu, \"heap_responder_bytes\": %llu, \"heap_ports_bytes\": %llu,"
              " \"heap_node_bytes\": %llu, \"heap_in_use_bytes\": %llu, \"sizeof_ecu_bytes\": %llu}\n",
              u(memory.model), u(memory.responder), u(memory.ports), u(memory.node), u(memory.total),
              u(sizeof(ecu::Ecu)));
}

int fail(const std::string& message) {
  std::fprintf(stderr, "erm-ecu: %s\n", message.c_str());
  return kFailure;
}

int run(const Options& options) {
  ecu::EcuConfig config;
  ecu::SeenNames in_files, in_sets;
  for (int k = 0; k < options.config_count; ++k)
    if (std::string problem = ecu::apply_config_file(config, options.configs[static_cast<std::size_t>(k)], &in_files); !problem.empty())
      return fail(problem);
  for (int k = 0; k < options.set_count; ++k)
    if (std::string problem = ecu::apply_assignments(config, options.sets[static_cast<std::size_t>(k)], "--set", &in_sets); !problem.empty())
      return fail(problem);
  if (options.print_config) {
    std::fputs(ecu::describe_parameters(config).c_str(), stdout);
    return 0;
  }
  if (std::string problem = ecu::validate(config); !problem.empty()) return fail(problem);
  if (!options.check && (!options.can || !options.camera))
    return usage_error("--can IFACE and --camera shm:NAME name the vehicle's ports", "(or --check)");
  // Every argument is checked before anything is opened: a bad one fails at once, not after the
  // CAN port and a 10 s wait for the camera.
  if (options.camera && (std::strncmp(options.camera, "shm:", 4) != 0 || drivers::shm_channel_name(options.camera + 4).empty()))
    return usage_error("--camera: expected shm:NAME (a POSIX shared-memory name: 1 to 255 characters, no '/'), got",
                       base::echo(options.camera).c_str());
  if (options.log)
    if (std::string problem = drivers::CandumpLog::check_path(options.log); !problem.empty()) return fail(problem);

  // Start-up: everything allocated here, nothing per tick. The heap each step takes is its
  // owner's arena (reported by --check).
  StartupMemory memory;
  std::size_t heap = drivers::heap_in_use_bytes();
  const auto taken = [&heap] {
    const std::size_t now = drivers::heap_in_use_bytes();
    const std::size_t step = now - heap;
    heap = now;
    return step;
  };
  auto model = ecu::load_int8_observation_model(config.model_path);
  if (!model.ok()) return fail(model.error());
  memory.model = taken();
  auto responder = ecu::make_configured_responder(config);
  if (!responder.ok()) return fail(responder.error());
  memory.responder = taken();
  drivers::PosixClock clock;
  if (options.check) {
    auto bus = std::make_unique<drivers::LoopbackCanBus>(clock);  // its queues: too big for a stack frame
    auto camera = std::make_unique<drivers::FrameMailbox>();
    memory.ports = taken();
    auto node = std::make_unique<ecu::Ecu>(*model.value(), *responder.value(), *camera, bus->node_a(), clock, &clock);
    if (node->configure(config.supervisor) != base::Status::ok) return fail("supervisor: configuration refused");
    memory.node = taken();
    memory.total = heap;
    print_check(options, config, memory);
    return 0;
  }

  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal, on_signal);
  drivers::SocketCanConfig can_config;
  can_config.interface = options.can;
  // The messages the node consumes, and its own two: read from the bus, they are another
  // sender's (the socket never returns our own frames), counted as ID conflicts.
  can_config.receive_ids = {codec::kPolicyCommandId, codec::kTestTriggerId, codec::kVehicleStatusId,
                            codec::kActuatorCommandId, codec::kErmStatusId};
  auto can = drivers::SocketCanPort::open(can_config);
  if (!can.ok()) return fail(can.error());
  // From here on no frame is missed: a simulator in lockstep may start (the line says when).
  std::fprintf(stderr, "erm-ecu: listening on %s, waiting for the camera %s\n", options.can, options.camera);
  auto camera = open_camera(options.camera + 4, options.camera_wait_s);
  if (!camera.ok()) return fail(camera.error());
  std::unique_ptr<drivers::CandumpLog> log;
  if (options.log) {
    auto opened = drivers::CandumpLog::open(options.log, options.can);
    if (!opened.ok()) return fail(opened.error());
    log = std::move(opened).take();
  }
  ecu::apply_rt_setup(config, "erm-ecu");

  // The node's ports: in lockstep the handshake's, else the real ones; logged if asked.
  std::unique_ptr<ecu::LockstepPorts> lockstep;
  if (options.lockstep) lockstep = std::make_unique<ecu::LockstepPorts>(*can.value(), *camera.value());
  hal::CanPort& bus = lockstep ? lockstep->bus() : *can.value();
  hal::CameraSource& frames = lockstep ? lockstep->camera() : *camera.value();
  const hal::Clock& node_clock = lockstep ? lockstep->clock() : clock;
  std::optional<drivers::LoggedCanPort> logged;
  if (log) logged.emplace(bus, node_clock, *log);
  auto node = std::make_unique<ecu::Ecu>(*model.value(), *responder.value(), frames, logged ? *logged : bus, node_clock, &clock);
  if (node->configure(config.supervisor) != base::Status::ok) return fail("supervisor: configuration refused");
  auto latency = std::make_unique<ecu::LatencyHistogram>();

  std::uint64_t ticks = 0;
  std::optional<executive::FixedRateLoop> loop;
  if (lockstep) {
    bool no_vehicle = false;
    ticks = run_lockstep(*lockstep, *node, can.value()->native_handle(), options.ticks, no_vehicle);
    if (no_vehicle) return fail("lockstep: no vehicle tick on " + std::string(options.can) + " within 60 s");
  } else {
    loop.emplace(clock, std::chrono::milliseconds(config.period_ms));
    RealTimeTask task(*node, clock, *latency);
    g_loop = &*loop;
    loop->start();
    ticks = loop->run(task, static_cast<std::uint64_t>(options.ticks));
    g_loop = nullptr;
  }
  const std::string log_problem = log ? log->finish() : std::string();  // the log whole, or why not
  print_summary(options, ticks, *node, loop ? &loop->stats() : nullptr, *latency, lockstep.get(), *can.value(), *camera.value(), log.get());
  return log_problem.empty() ? 0 : fail(log_problem);
}

}  // namespace
}  // namespace erm

int main(int argc, char** argv) {
  erm::Options options;
  if (const int parsed = erm::parse(argc, argv, options); parsed != 0) return parsed < 0 ? 0 : parsed;
  return erm::run(options);
}
