#include "sim/experiment/thresholds.hpp"

#include "runtime/cli/json_value.hpp"

namespace erm::sim {

std::map<char, double> read_thresholds(const std::string& path, const std::string& key) {
  std::map<char, double> out;
  const auto doc = cli::read_json_file(path);
  for (const auto& [name, field] : cli::JsonField(doc, path).at("locations").members()) {
    if (name.size() != 1 || name[0] < 'A' || name[0] > 'Z') field.fail("expected a location letter A-Z");
    out[name[0]] = field.at(key).number_in(0.0, 1e9);
  }
  return out;
}

}  // namespace erm::sim
