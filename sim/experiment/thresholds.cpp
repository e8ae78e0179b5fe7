#include "sim/experiment/thresholds.hpp"

#include "hal/types/image.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::sim {

static_assert(kMaxUle == static_cast<double>(hal::kImageValues), "e_t is a sum over the frame's values, each at most 1");

std::map<char, double> read_thresholds(const std::string& path, const std::string& key) {
  std::map<char, double> out;
  const auto doc = cli::read_json_file(path);
  const cli::JsonField root(doc, path);
  const std::string& format = root.at("format").as_string();
  if (format != "erm-thresholds/1")
    root.at("format").fail("expected 'erm-thresholds/1', got " + cli::quote(format));
  for (const auto& [name, field] : root.at("locations").members()) {
    if (name.size() != 1 || name[0] < 'A' || name[0] > 'Z') field.fail("expected a location letter A-Z");
    out[name[0]] = field.at(key).number_in(0.0, kMaxUle);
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
