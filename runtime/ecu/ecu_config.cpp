#include "runtime/ecu/ecu_config.hpp"

#include <charconv>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <vector>

#include "algorithms/bo/responder_registry.hpp"
#include "drivers/file/input_file.hpp"
#include "hal/base/message_text.hpp"

namespace erm::ecu {
namespace {

// One row of the table. `set` returns the problem ("must be in [1, 64], got 80"), or "" when
// the value was taken; the caller adds where and which parameter.
struct Parameter {
  const char* name;
  const char* unit;
  const char* meaning;
  std::string range;
  std::function<std::string(EcuConfig&, std::string_view)> set;
  std::function<std::string(const EcuConfig&)> get;
};

std::string quoted(std::string_view text) { return base::quote(text); }  // escaped, cut at 80 characters

// False unless the whole text is one finite number.
bool parse_number(std::string_view text, double& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(value);
}

using base::format_number;

std::string range_text(double min, double max) { return "[" + format_number(min) + ", " + format_number(max) + "]"; }

template <class T>
Parameter number(const char* name, const char* unit, double min, double max, const char* meaning,
                 T& (*field)(EcuConfig&)) {
  const bool integral = std::is_integral_v<T>;
  return {name, unit, meaning, range_text(min, max) + (integral ? " integer" : ""),
          [=](EcuConfig& c, std::string_view text) -> std::string {
            double value = 0.0;
            if (!parse_number(text, value)) return "expected a number, got " + quoted(text);
            if (integral && value != std::floor(value)) return "expected an integer, got " + quoted(text);
            if (value < min || value > max) return "must be in " + range_text(min, max) + ", got " + quoted(text);
            field(c) = static_cast<T>(value);
            return {};
          },
          [=](const EcuConfig& c) { return format_number(static_cast<double>(field(const_cast<EcuConfig&>(c)))); }};
}

Parameter flag(const char* name, const char* meaning, bool& (*field)(EcuConfig&)) {
  return {name, "", meaning, "true|false",
          [=](EcuConfig& c, std::string_view text) -> std::string {
            if (text != "true" && text != "false") return "expected true or false, got " + quoted(text);
            field(c) = text == "true";
            return {};
          },
          [=](const EcuConfig& c) -> std::string { return field(const_cast<EcuConfig&>(c)) ? "true" : "false"; }};
}

// A word from a fixed list, stored as the enum value at the same index.
template <class T>
Parameter choice(const char* name, const char* meaning, std::vector<std::string> words, std::vector<T> values,
                 T& (*field)(EcuConfig&)) {
  std::string range;
  for (const auto& w : words) range += (range.empty() ? "" : "|") + w;
  return {name, "", meaning, range,
          [=](EcuConfig& c, std::string_view text) -> std::string {
            for (std::size_t i = 0; i < words.size(); ++i)
              if (words[i] == text) {
                field(c) = values[i];
                return {};
              }
            return "expected one of " + range + ", got " + quoted(text);
          },
          [=](const EcuConfig& c) {
            for (std::size_t i = 0; i < words.size(); ++i)
              if (values[i] == field(const_cast<EcuConfig&>(c))) return words[i];
            return std::string("?");
          }};
}

// A name of the firmware's responder registry; a pattern such as hold:A1:A2 with its values.
Parameter responder_choice() {
  const std::string range = bo::responder_registry().names("|");
  return {"response.responder", "", "who answers an emergency", range,
          [=](EcuConfig& c, std::string_view text) -> std::string {
            if (bo::responder_registry().find(text) == nullptr) return "expected one of " + range + ", got " + quoted(text);
            c.responder = text;
            return {};
          },
          [](const EcuConfig& c) { return c.responder; }};
}

const std::vector<Parameter>& table() {
  using bo::FirstAction;
  // One parameter per call, aligned by hand (clang-format breaks calls with lambda arguments badly).
  // clang-format off
  static const std::vector<Parameter> parameters = {
      {"model.path", "", "the VAE: .ermq = int8 (the default), .safetensors = float", "file",
       [](EcuConfig& c, std::string_view t) -> std::string {
         if (t.empty()) return "expected a file name";
         if (t.size() >= 4096) return "a path of " + std::to_string(t.size()) + " characters, longer than a path can be (4095)";
         c.model_path = t;
         return {};
       },
       [](const EcuConfig& c) { return c.model_path; }},
      number("detector.ule", "e_t", 0.0, 12288.0, "ULe: the threshold on the detector's statistic of e_t (summed squared error on [0, 1]; 0 = unset)",
             +[](EcuConfig& c) -> double& { return c.supervisor.detector.ule; }),
      number("detector.window", "ticks", 3, 64, "M: errors in the quadratic fit",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.window_size; }),
      number("detector.horizon", "ticks", 1, 100, "K: ticks extrapolated ahead",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.horizon_steps; }),
      number("detector.confirm", "ticks", 1, 100, "q: last extrapolated values that must all exceed ULe",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.confirm_steps; }),
      choice<executive::DetectorSignal>("detector.signal", "what the detector watches: e_t over the corridor ahead (the product's) or the whole frame (the paper's)",
                                        {"corridor", "whole_frame"}, {executive::DetectorSignal::corridor, executive::DetectorSignal::whole_frame},
                                        +[](EcuConfig& c) -> executive::DetectorSignal& { return c.supervisor.signal; }),
      choice<detection::DetectionRule>("detector.rule", "persistence: k of the last n values over ULe (the product's); extrapolate: the paper's quadratic",
                                       {"persistence", "extrapolate"}, {detection::DetectionRule::persistence, detection::DetectionRule::extrapolate},
                                       +[](EcuConfig& c) -> detection::DetectionRule& { return c.supervisor.detector.rule; }),
      number("detector.median", "ticks", 1, 9, "W: a running median of the last W errors before the rule (odd; 1 = none)",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.median_window; }),
      number("detector.persist_count", "ticks", 1, 64, "k: values of the last n that must exceed ULe (persistence)",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.persistence_count; }),
      number("detector.persist_window", "ticks", 1, 64, "n: the last values persistence looks at (<= detector.window)",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.detector.persistence_window; }),
      number("corridor.half_width", "m", 0.1, 10.0, "half the corridor's width about the car's path",
             +[](EcuConfig& c) -> double& { return c.supervisor.corridor.half_width_m; }),
      number("corridor.max_range", "m", 2.0, 200.0, "the corridor's reach from the rear axle",
             +[](EcuConfig& c) -> double& { return c.supervisor.corridor.max_range_m; }),
      number("camera.fov_deg", "deg", 20.0, 120.0, "the camera's horizontal field of view (square pixels)",
             +[](EcuConfig& c) -> double& { return c.supervisor.camera.horizontal_fov_deg; }),
      number("camera.mount_x", "m", -10.0, 10.0, "the camera ahead of the rear axle",
             +[](EcuConfig& c) -> double& { return c.supervisor.camera.mount_x_m; }),
      number("camera.mount_y", "m", -2.0, 2.0, "the camera left of the centre line",
             +[](EcuConfig& c) -> double& { return c.supervisor.camera.mount_y_m; }),
      number("camera.mount_z", "m", 0.1, 5.0, "the camera above the ground",
             +[](EcuConfig& c) -> double& { return c.supervisor.camera.mount_z_m; }),
      number("camera.pitch_deg", "deg", -30.0, 30.0, "the camera's pitch (negative: down)",
             +[](EcuConfig& c) -> double& { return c.supervisor.camera.pitch_deg; }),
      flag("detector.arm_when_steady", "fire only once the window held steady driving under the policy (false: whenever it is full)",
           +[](EcuConfig& c) -> bool& { return c.supervisor.arming.require_steady; }),
      number("detector.steady_min_speed", "m/s", 0.0, 100.0, "slowest speed that counts as steady driving",
             +[](EcuConfig& c) -> double& { return c.supervisor.arming.min_speed_mps; }),
      number("detector.steady_speed_spread", "m/s", 0.01, 100.0, "largest spread (max - min) of the speed over the window that counts as steady",
             +[](EcuConfig& c) -> double& { return c.supervisor.arming.max_speed_spread_mps; }),
      responder_choice(),
      number("response.steps", "ticks", 1, 30, "N: ticks the responder owns the actuators",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.response_steps; }),
      number("response.seed", "", 0, 9.007e15, "seed of the random responder and of GP-UCB's random first action",
             +[](EcuConfig& c) -> std::uint64_t& { return c.responder_seed; }),
      choice<FirstAction>("response.first_action", "GP-UCB's data-free first step", {"neutral", "policy", "random"},
                          {FirstAction::neutral, FirstAction::policy, FirstAction::random},
                          +[](EcuConfig& c) -> FirstAction& { return c.bo.first_action; }),
      number("response.length_scale", "action", 0.01, 10.0, "GP-UCB's Matern 5/2 length-scale in both action components (the MAP fit's start when fitting)",
             +[](EcuConfig& c) -> double& { return c.bo.gp.kernel.length_scales[0]; }),
      number("response.smoothing_window", "ticks", 1, 30, "moving average over e_t before the error-rate",
             +[](EcuConfig& c) -> std::size_t& { return c.bo.smoothing.window; }),
      choice<gp::MeanKind>("response.gp_mean", "GP-UCB's prior mean: ml = BoTorch's constant at its ML value (D2), zero = 0",
                           {"ml", "zero"}, {gp::MeanKind::ml_constant, gp::MeanKind::fixed},
                           +[](EcuConfig& c) -> gp::MeanKind& { return c.bo.gp.mean_kind; }),
      flag("response.fit_hyperparameters", "GP-UCB option of D2: MAP-fit length-scales and output scale every step",
           +[](EcuConfig& c) -> bool& { return c.bo.fit_hyperparameters; }),
      number("response.fit_iterations", "", 1, 50, "quasi-Newton steps of that fit per response step (its bound)",
             +[](EcuConfig& c) -> std::size_t& { return c.bo.fit_iterations; }),
      flag("response.centre_targets", "GP-UCB variant beyond METHOD.md: penalised rates centred on their mean",
           +[](EcuConfig& c) -> bool& { return c.bo.centre_targets; }),
      number("response.hold_ticks", "ticks", 1, 30, "GP-UCB variant beyond METHOD.md: each action held this long (1 = the paper's)",
             +[](EcuConfig& c) -> std::size_t& { return c.bo.hold_ticks; }),
      number("failsafe.frame_timeout_ms", "ms", 1, 10'000, "oldest camera frame still fresh",
             +[](EcuConfig& c) -> std::int64_t& { return c.supervisor.frame_timeout_ms; }),
      number("failsafe.policy_timeout_ms", "ms", 1, 10'000, "oldest policy command still fresh",
             +[](EcuConfig& c) -> std::int64_t& { return c.supervisor.policy_timeout_ms; }),
      number("failsafe.vehicle_timeout_ms", "ms", 1, 10'000, "oldest vehicle status still fresh (needed while detector.arm_when_steady)",
             +[](EcuConfig& c) -> std::int64_t& { return c.supervisor.vehicle_timeout_ms; }),
      number("failsafe.recovery_ticks", "ticks", 1, 1'000, "healthy ticks in a row that end the failsafe",
             +[](EcuConfig& c) -> std::size_t& { return c.supervisor.recovery_ticks; }),
      number("loop.period_ms", "ms", 1, 1'000, "tick period (50 = 20 Hz, the paper's)",
             +[](EcuConfig& c) -> std::int64_t& { return c.period_ms; }),
      flag("rt.lock_memory", "mlockall: no page faults on the tick path", +[](EcuConfig& c) -> bool& { return c.lock_memory; }),
      number("rt.prefault_stack_kib", "KiB", 0, 65'536, "stack touched at start-up (0 = skip)",
             +[](EcuConfig& c) -> std::size_t& { return c.prefault_stack_kib; }),
      number("rt.fifo_priority", "", 0, 99, "SCHED_FIFO priority (0 = ordinary scheduling)",
             +[](EcuConfig& c) -> int& { return c.fifo_priority; }),
      number("rt.cpu", "", -1, 1023, "CPU to pin the tick to (-1 = any)", +[](EcuConfig& c) -> int& { return c.cpu; }),
  };
  // clang-format on
  return parameters;
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

}  // namespace

std::string set_parameter(EcuConfig& config, std::string_view name, std::string_view value, const std::string& where) {
  for (const Parameter& p : table()) {
    if (name != p.name) continue;
    if (std::string problem = p.set(config, value); !problem.empty()) return where + ": " + std::string(name) + ": " + problem;
    // The GP's length-scale is one number for both action components.
    config.bo.gp.kernel.length_scales[1] = config.bo.gp.kernel.length_scales[0];
    return {};
  }
  return where + ": unknown parameter " + quoted(name) + " (erm-ecu --print-config lists them)";
}

std::string apply_config_text(EcuConfig& config, std::string_view text, const std::string& source, SeenNames* shared) {
  text = drivers::without_bom(text);  // else the first name reads "\u{feff}detector.ule"
  SeenNames own;
  SeenNames& seen = shared != nullptr ? *shared : own;
  std::size_t line_number = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_number;
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_number);
    const auto equals = line.find('=');
    if (equals == std::string_view::npos) return where + ": expected 'name = value', got " + quoted(line);
    const std::string_view name = trim(line.substr(0, equals));
    if (!seen.insert(std::string(name)).second) return where + ": " + base::echo(name) + ": given twice";
    if (std::string problem = set_parameter(config, name, trim(line.substr(equals + 1)), where); !problem.empty()) return problem;
  }
  return {};
}

std::string apply_config_file(EcuConfig& config, const std::string& path, SeenNames* seen) {
  const auto text = drivers::read_input_file(path, kMaxConfigFileBytes, "a configuration file");
  if (!text.ok()) return text.error();
  return apply_config_text(config, text.value(), path, seen);
}

std::string apply_assignments(EcuConfig& config, std::string_view list, const std::string& source, SeenNames* shared) {
  SeenNames own;
  SeenNames& seen = shared != nullptr ? *shared : own;
  while (!list.empty()) {
    const auto comma = list.find(',');
    const std::string_view item = trim(list.substr(0, comma));
    list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
    if (item.empty()) continue;
    const auto equals = item.find('=');
    if (equals == std::string_view::npos) return source + ": expected NAME=VALUE, got " + quoted(item);
    const std::string_view name = trim(item.substr(0, equals));
    if (!seen.insert(std::string(name)).second) return source + ": " + base::echo(name) + ": given twice";
    if (std::string problem = set_parameter(config, name, trim(item.substr(equals + 1)), source); !problem.empty()) return problem;
  }
  return {};
}

std::string validate(const EcuConfig& config) {
  if (config.supervisor.detector.confirm_steps > config.supervisor.detector.horizon_steps)
    return "detector.confirm: must be <= detector.horizon (" + std::to_string(config.supervisor.detector.horizon_steps) +
           "), got " + std::to_string(config.supervisor.detector.confirm_steps);
  const detection::DetectorConfig& d = config.supervisor.detector;
  if (d.median_window % 2 == 0) return "detector.median: must be odd (a middle value), got " + std::to_string(d.median_window);
  if (d.persistence_count > d.persistence_window)
    return "detector.persist_count: must be <= detector.persist_window (" + std::to_string(d.persistence_window) + "), got " +
           std::to_string(d.persistence_count);
  if (d.persistence_window > d.window_size)
    return "detector.persist_window: must be <= detector.window (" + std::to_string(d.window_size) + "), got " +
           std::to_string(d.persistence_window);
  // After the fields' own checks, so that a configuration's first problem is named even before its ULe is known.
  if (!(config.supervisor.detector.ule > 0.0))
    return "detector.ule: not set (the calibrated ULe of the place for this detector, e.g. runtime/models/vae.thresholds.json: "
           "ule_product for the product default, ule for the paper's rule)";
  if (const char* problem = executive::validate(config.supervisor); *problem != '\0') return std::string("supervisor: ") + problem;
  bo::ResponderConfig responder = config.bo;
  responder.response_steps = config.supervisor.response_steps;
  if (const char* problem = bo::validate(responder); *problem != '\0') return std::string("response: ") + problem;
  return {};
}

std::string describe_parameters(const EcuConfig& config) {
  std::ostringstream out;
  for (const Parameter& p : table()) {
    out << "  " << p.name << " = " << p.get(config) << "\n      " << p.meaning << "; " << p.range;
    if (*p.unit != '\0') out << " (" << p.unit << ")";
    out << "\n";
  }
  return out.str();
}

std::string to_config_text(const EcuConfig& config) {
  std::ostringstream out;
  for (const Parameter& p : table()) out << p.name << " = " << p.get(config) << "\n";
  return out.str();
}

}  // namespace erm::ecu
