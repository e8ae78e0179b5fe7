#include "sim/experiment/thresholds.hpp"

#include "hal/types/image.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::sim {

static_assert(kMaxUle == static_cast<double>(hal::kImageValues), "e_t is a sum over the frame's values, each at most 1");

std::string ule_key_for(const executive::SupervisorConfig& config) {
  if (executive::matches_preset(config, executive::DetectorPreset::product)) return kProductUleKey;
  if (executive::matches_preset(config, executive::DetectorPreset::paper)) return "ule";
  return {};
}

namespace {

// The product thresholds are the preset's only: the file's block must describe it.
void check_product_block(const cli::JsonField& root) {
  executive::SupervisorConfig product;
  executive::apply_preset(product, executive::DetectorPreset::product);
  const detection::DetectorConfig& d = product.detector;
  const cli::JsonField block = root.at("product_detector");
  const std::string signal = block.at("signal").as_string();
  if (signal != "corridor" || product.signal != executive::DetectorSignal::corridor)
    block.at("signal").fail("calibrated for " + cli::quote(signal) + ", the product default watches the corridor: re-calibrate");
  const std::string rule = block.at("rule").as_string();
  if (rule != (d.rule == detection::DetectionRule::persistence ? "persistence" : "extrapolate"))
    block.at("rule").fail("calibrated for " + cli::quote(rule) + ", not the product default's rule: re-calibrate");
  const std::pair<const char*, std::size_t> counts[] = {{"window_size", d.window_size},
                                                        {"median_window", d.median_window},
                                                        {"persistence_count", d.persistence_count},
                                                        {"persistence_window", d.persistence_window}};
  for (const auto& [name, value] : counts) {
    const double v = block.at(name).number_in(0.0, 1000.0);
    if (v != static_cast<double>(value))
      block.at(name).fail("calibrated for " + std::to_string(static_cast<long>(v)) + ", the product default has " +
                          std::to_string(value) + ": re-calibrate");
  }
}

}  // namespace

std::map<char, double> read_thresholds(const std::string& path, const std::string& key) {
  std::map<char, double> out;
  const auto doc = cli::read_json_file(path);
  const cli::JsonField root(doc, path);
  const std::string& format = root.at("format").as_string();
  if (format != "erm-thresholds/1")
    root.at("format").fail("expected 'erm-thresholds/1', got " + cli::quote(format));
  if (key == kProductUleKey) check_product_block(root);
  for (const auto& [name, field] : root.at("locations").members()) {
    if (name.size() != 1 || name[0] < 'A' || name[0] > 'Z') field.fail("expected a location letter A-Z");
    const double ule = field.at(key).number_in(0.0, kMaxUle);
    // 0 is erm-ecu's "unset": a file that says 0 would leave the detector without a threshold.
    if (!(ule > 0.0)) field.at(key).fail("must be > 0 (0 leaves detector.ule unset), got 0");
    out[name[0]] = ule;
  }
  return out;
}

double read_threshold(const std::string& path, char location, const std::string& key) {
  const auto all = read_thresholds(path, key);
  const auto it = all.find(location);
  if (it == all.end())
    throw cli::InputError(path + ": locations: no location '" + std::string(1, location) + "' (the scenario's), key " +
                          cli::quote(key));
  return it->second;
}

}  // namespace erm::sim
