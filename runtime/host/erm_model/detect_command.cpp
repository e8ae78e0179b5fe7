// erm-model detect: replays the emergency detector (METHOD.md section 4) over a logged series
// of reconstruction errors, to check a threshold or a detector setting offline.

#include <iostream>
#include <optional>

#include "algorithms/detection/emergency_detector.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/erm_model/commands.hpp"

namespace erm::tools {

int detect_command(int argc, const char* const* argv) {
  cli::Args args("erm-model detect",
                 "Runs the emergency detector over a series of errors e_t (one per tick) and reports\n"
                 "the ticks at which it fires: a quadratic fit of the last M errors, extrapolated K\n"
                 "ticks ahead, fires when the last q extrapolated values all exceed ULe.");
  args.required("errors", "FILE", "errors e_t: one value per line, or CSV with --column")
      .option("column", "NAME", "CSV column holding the errors")
      .required("ule", "E", "threshold ULe on e_t (summed squared error on [0, 1])")
      .option("window", "M", "errors in the fit", "15")
      .option("horizon", "K", "ticks extrapolated ahead", "7")
      .option("confirm", "Q", "extrapolated values that must exceed ULe", "3")
      .flag("json", "print JSON (ticks, first_fire_tick, fire_ticks, margins)");
  if (!args.parse(argc, argv, 2)) return 0;

  detection::DetectorConfig config;
  config.ule = args.get_double("ule");
  // detector.ule's range (erm-ecu --print-config): e_t of a 64 x 64 x 3 frame on [0, 1] is in [0, 12288].
  if (!(config.ule >= 0.0 && config.ule <= 12288.0))
    throw cli::UsageError("--ule: must be in [0, 12288], got " + cli::quote(args.get("ule")));
  config.window_size = static_cast<std::size_t>(args.get_int("window", 3, detection::EmergencyDetector::kMaxWindow));
  config.horizon_steps = static_cast<std::size_t>(args.get_int("horizon", 1, detection::EmergencyDetector::kMaxHorizon));
  config.confirm_steps = static_cast<std::size_t>(args.get_int("confirm", 1, static_cast<long>(config.horizon_steps)));
  detection::EmergencyDetector detector;
  if (detector.configure(config) != base::Status::ok) throw cli::UsageError("invalid detector configuration");

  const std::string path = args.get("errors");
  const auto errors = cli::read_numbers(path, args.given("column") ? args.get("column") : "", 0.0,
                                        detection::kMaxReconstructionError);  // e_t's domain
  std::vector<std::optional<double>> margins;
  std::vector<std::size_t> fire_ticks;  // 1-based, as lines of a log are counted
  for (std::size_t t = 0; t < errors.size(); ++t) {
    const auto result = detector.step(errors[t]);
    if (!result.ok()) {
      // Cannot happen (read_numbers kept e_t's domain); said in words, the value as a number.
      throw std::runtime_error(path + ": value " + std::to_string(t + 1) + " (" + base::format_number(errors[t]) +
                               ") refused by the detector: e_t must be finite, in [0, 12288]");
    }
    const auto& d = result.value();
    margins.push_back(d.ready ? std::optional<double>(d.margin) : std::nullopt);
    if (d.fired) fire_ticks.push_back(t + 1);
  }

  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object().field("ticks", static_cast<std::uint64_t>(errors.size())).field("ule", config.ule);
    json.field("window", static_cast<std::uint64_t>(config.window_size))
        .field("horizon", static_cast<std::uint64_t>(config.horizon_steps))
        .field("confirm", static_cast<std::uint64_t>(config.confirm_steps));
    json.key("first_fire_tick");
    if (fire_ticks.empty()) json.null();
    else json.value(static_cast<std::uint64_t>(fire_ticks.front()));
    json.key("fire_ticks").begin_array();
    for (auto t : fire_ticks) json.value(static_cast<std::uint64_t>(t));
    json.end_array().key("margins").begin_array();
    for (const auto& m : margins) m ? json.value(*m) : json.null();
    json.end_array().end_object();
    return 0;
  }
  std::cout << errors.size() << " ticks, ULe " << config.ule << ", M=" << config.window_size
            << " K=" << config.horizon_steps << " q=" << config.confirm_steps << "\n";
  if (fire_ticks.empty()) {
    std::cout << "no emergency detected\n";
  } else {
    std::cout << "first detection at tick " << fire_ticks.front() << " (e_t = " << errors[fire_ticks.front() - 1]
              << ", margin " << *margins[fire_ticks.front() - 1] << "); fired on " << fire_ticks.size()
              << " ticks\n";
  }
  return 0;
}

}  // namespace erm::tools
