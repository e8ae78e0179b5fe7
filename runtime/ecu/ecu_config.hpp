#pragma once
// erm-ecu's configuration: one typed parameter table (PX4's habit: name, default, allowed
// range, unit, meaning) behind a plain `name = value` file and `--set name=value` on the
// command line. Read and validated once at start-up; a bad entry is one line naming the
// file, line, parameter and value. The tick never sees text.
//
//   # erm-ecu.conf
//   model.path = runtime/models/vae.ermq
//   detector.ule = 40           # e_t: summed squared error on [0, 1]
//   response.responder = bo

#include <cstddef>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "hal/types/time.hpp"
#include "runtime/executive/supervisor_config.hpp"

namespace erm::ecu {

struct EcuConfig {
  std::string model_path = "runtime/models/vae.ermq";  // .ermq: int8 (default); .safetensors: float
  std::string responder = "bo";                        // a name of bo::responder_registry()
  std::uint64_t responder_seed = 1;
  // The product's detector (executive::DetectorPreset::product). detector.ule starts unset (0):
  // it belongs to the place the vehicle drives and to the preset (per location, calibrated with
  // the model); validate() refuses a configuration without one.
  executive::SupervisorConfig supervisor = [] {
    executive::SupervisorConfig c;
    executive::apply_preset(c, executive::DetectorPreset::product);
    c.detector.ule = 0.0;
    return c;
  }();
  bo::ResponderConfig bo{};
  std::int64_t period_ms = hal::kTickPeriod_ms;  // 20 Hz
  // Optional real-time set-up (drivers/rt): each step is reported, none is fatal.
  bool lock_memory = false;
  std::size_t prefault_stack_kib = 0;
  int fifo_priority = 0;  // 0: off
  int cpu = -1;           // -1: not pinned
};

// Each function below returns the first problem as one line, "FILE:LINE: name: problem" (or
// "--set: name: problem"), or "" when everything was applied. The firmware is built without
// exceptions: errors are values here as on the tick path.

// Sets one parameter from its text; `where` prefixes the problem ("erm-ecu.conf:7").
[[nodiscard]] std::string set_parameter(EcuConfig& config, std::string_view name, std::string_view value, const std::string& where);

// The names given so far, shared by the calls that must not repeat one: every --config file of
// a command line, or every --set (a --set may override a file, not another --set).
using SeenNames = std::set<std::string, std::less<>>;

// Applies every `name = value` line of `text` (# starts a comment; blank lines are ignored;
// a parameter given twice is an error, also when `seen` holds it from an earlier call). `source`
// names the text in problems.
[[nodiscard]] std::string apply_config_text(EcuConfig& config, std::string_view text, const std::string& source,
                                            SeenNames* seen = nullptr);
// The file (at most kMaxConfigFileBytes; a directory or a device refused by name), as above.
[[nodiscard]] std::string apply_config_file(EcuConfig& config, const std::string& path, SeenNames* seen = nullptr);
inline constexpr std::uint64_t kMaxConfigFileBytes = 1ull << 20;

// Comma-separated NAME=VALUE items (erm-ecu's --set), a name given twice refused as in the file.
[[nodiscard]] std::string apply_assignments(EcuConfig& config, std::string_view list, const std::string& source,
                                            SeenNames* seen = nullptr);

// Cross-field checks (the supervisor's and the responder's own validation, response length),
// after every source has been applied. The problem names the parameter.
[[nodiscard]] std::string validate(const EcuConfig& config);

// The table: one line per parameter with its current value, range or choices, unit, meaning.
std::string describe_parameters(const EcuConfig& config);
// A config file that reads back to `config`.
std::string to_config_text(const EcuConfig& config);

}  // namespace erm::ecu
