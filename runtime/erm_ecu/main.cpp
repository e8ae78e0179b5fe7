// erm-ecu: the firmware binary. It reads and validates its configuration, loads the int8 VAE,
// makes the responder, sets up real time (each step reported, none fatal) and configures the
// firmware node (runtime/ecu) on the vehicle's ports, then runs the 20 Hz loop.
//
// It links no host or simulator code (CMake checks it: toolchain/cmake/ErmFirmwareCheck.cmake),
// so its command line is parsed here, by hand. The vehicle's ports (SocketCAN and the shared-
// memory camera) come with issue 19; until then --check runs the whole start-up on unconnected
// in-process ports and reports, and `erm-sim ecu` runs this node beside the simulated vehicle.

#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <string_view>

#include "drivers/camera/frame_mailbox.hpp"
#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/posix_clock.hpp"
#include "runtime/ecu/ecu.hpp"
#include "runtime/ecu/ecu_config.hpp"
#include "runtime/ecu/observation_loader.hpp"
#include "runtime/ecu/startup.hpp"

namespace erm {
namespace {

constexpr const char* kUsage =
    "usage: erm-ecu [--config FILE] [--set NAME=VALUE,...] (--check | --print-config)\n"
    "\n"
    "The firmware: the 20 Hz supervisor (camera -> int8 VAE -> e_t -> detector -> responder or\n"
    "policy -> actuator command). Configuration: a `name = value` file, then --set.\n"
    "\n"
    "  --config FILE        configuration file (name = value lines; runtime/ecu/erm-ecu.conf)\n"
    "  --set NAME=VALUE,... parameters over the file's, comma-separated\n"
    "  --print-config       print the parameter table with the values in effect, and exit\n"
    "  --check              the whole start-up (configuration, model, responder, supervisor) on\n"
    "                       unconnected ports; report and exit\n"
    "  --help               this text\n"
    "\n"
    "The vehicle's ports (SocketCAN, the shared-memory camera) are not in this build yet;\n"
    "`erm-sim ecu` runs this node beside the simulated vehicle.\n";

struct Options {
  const char* config = nullptr;
  const char* set = nullptr;
  bool print_config = false;
  bool check = false;
};

// Exit statuses as the host tools': 2 for usage, 1 for everything else.
constexpr int kUsageError = 2;
constexpr int kFailure = 1;

int usage_error(const char* what, const char* value) {
  std::fprintf(stderr, "erm-ecu: %s%s%s (erm-ecu --help)\n", what, value ? " " : "", value ? value : "");
  return kUsageError;
}

// 0 when parsed, -1 after --help, else the exit status of the error.
int parse(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool takes_value = arg == "--config" || arg == "--set";
    if (takes_value && i + 1 >= argc) return usage_error("missing value after", argv[i]);
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return -1;
    }
    if (arg == "--config") options.config = argv[++i];
    else if (arg == "--set") options.set = argv[++i];
    else if (arg == "--print-config") options.print_config = true;
    else if (arg == "--check") options.check = true;
    else return usage_error("unknown option", argv[i]);
  }
  return 0;
}

int run(const Options& options) {
  ecu::EcuConfig config;
  if (options.config) ecu::apply_config_file(config, options.config);
  if (options.set) ecu::apply_assignments(config, options.set, "--set");
  if (options.print_config) {
    std::fputs(ecu::describe_parameters(config).c_str(), stdout);
    return 0;
  }
  ecu::validate(config);
  if (!options.check) {
    std::fputs("erm-ecu: no vehicle ports in this build yet (SocketCAN: issue 19); --check runs the start-up, "
               "erm-sim ecu runs the node beside the simulated vehicle\n",
               stderr);
    return kUsageError;
  }

  // Start-up: everything allocated here, nothing per tick.
  auto model = ecu::load_int8_observation_model(config.model_path);
  if (!model.ok()) return std::fprintf(stderr, "erm-ecu: %s\n", model.error().c_str()), kFailure;
  auto responder = ecu::make_configured_responder(config);
  if (!responder.ok()) return std::fprintf(stderr, "erm-ecu: %s\n", responder.error().c_str()), kFailure;
  ecu::apply_rt_setup(config, "erm-ecu");
  drivers::PosixClock clock;
  drivers::LoopbackCanBus bus(clock);
  auto camera = std::make_unique<drivers::FrameMailbox>();
  auto node = std::make_unique<ecu::Ecu>(*model.value(), *responder.value(), *camera, bus.node_a(), clock, &clock);
  if (node->configure(config.supervisor) != base::Status::ok)
    return std::fputs("erm-ecu: supervisor: configuration refused\n", stderr), kFailure;
  std::printf("erm-ecu: start-up complete: model %s (int8), responder %s, ULe %g, period %lld ms\n",
              config.model_path.c_str(), config.responder.c_str(), config.supervisor.detector.ule,
              static_cast<long long>(config.period_ms));
  return 0;
}

}  // namespace
}  // namespace erm

int main(int argc, char** argv) {
  erm::Options options;
  if (const int parsed = erm::parse(argc, argv, options); parsed != 0) return parsed < 0 ? 0 : parsed;
  try {
    return erm::run(options);
  } catch (const std::exception& e) {  // the configuration's errors (ecu::ConfigError), start-up only
    std::fprintf(stderr, "erm-ecu: %s\n", e.what());
    return erm::kFailure;
  }
}
