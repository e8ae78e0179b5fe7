#include "runtime/host/erm_model/parameter_list.hpp"

#include <set>
#include <sstream>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::tools {

calibration::Params parse_parameter_list(calibration::Distribution distribution, const std::string& text) {
  using cli::UsageError;
  const auto names = calibration::parameter_names(distribution);
  calibration::Params params;
  std::set<std::string> seen;
  std::stringstream in(text);
  std::string entry;
  while (std::getline(in, entry, ',')) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos) throw UsageError("--params: expected name=value, got " + cli::quote(entry));
    const std::string name = entry.substr(0, eq);
    const std::string value_text = entry.substr(eq + 1);
    bool known = false;
    for (const auto n : names) known = known || n == name;
    if (!known) {
      throw UsageError("--params: '" + name + "' is not a parameter of " +
                       std::string(calibration::to_string(distribution)));
    }
    const auto value = cli::parse_double(value_text);
    if (!value) throw UsageError("--params: " + name + ": not a number: " + cli::quote(value_text));
    if (!seen.insert(name).second) throw UsageError("--params: " + name + " given twice");
    calibration::set_parameter(params, name, *value);
  }
  for (const auto n : names) {
    if (!seen.count(std::string(n))) throw UsageError("--params: missing " + std::string(n));
  }
  if (const auto problem = calibration::validate(distribution, params); !problem.empty()) {
    throw UsageError("--params: " + problem);
  }
  return params;
}

}  // namespace erm::tools
