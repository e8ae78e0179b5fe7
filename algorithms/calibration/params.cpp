#include "algorithms/calibration/params.hpp"

#include <array>
#include <cmath>

#include "hal/base/message_text.hpp"

namespace erm::calibration {

namespace {

constexpr std::array<std::string_view, 4> kBurrNames = {"c", "d", "loc", "scale"};
constexpr std::array<std::string_view, 3> kLogNormalNames = {"s", "loc", "scale"};

struct Field {
  std::string_view name;
  double Params::*member;
};
constexpr Field kFields[] = {{"c", &Params::c},
                             {"d", &Params::d},
                             {"s", &Params::s},
                             {"loc", &Params::loc},
                             {"scale", &Params::scale}};

const Field* find_field(std::string_view name) {
  for (const Field& field : kFields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

std::string check_positive(std::string_view name, double value) {
  if (std::isfinite(value) && value > 0.0) return "";
  if (std::isnan(value)) return std::string(name) + " is missing or NaN";
  return std::string(name) + " must be > 0 (got " + base::format_number(value) + ")";
}

std::string check_finite(std::string_view name, double value) {
  if (std::isfinite(value)) return "";
  if (std::isnan(value)) return std::string(name) + " is missing or NaN";
  return std::string(name) + " must be finite (got " + base::format_number(value) + ")";
}

}  // namespace

std::optional<Distribution> parse_distribution(std::string_view name) {
  if (name == "burr3") return Distribution::burr3;
  if (name == "burr12") return Distribution::burr12;
  if (name == "lognorm") return Distribution::lognorm;
  if (name == "empirical") return Distribution::empirical;
  return std::nullopt;
}

std::string_view to_string(Distribution distribution) {
  switch (distribution) {
    case Distribution::burr3: return "burr3";
    case Distribution::burr12: return "burr12";
    case Distribution::lognorm: return "lognorm";
    case Distribution::empirical: return "empirical";
  }
  return "unknown";
}

std::span<const std::string_view> parameter_names(Distribution distribution) {
  switch (distribution) {
    case Distribution::burr3:
    case Distribution::burr12: return kBurrNames;
    case Distribution::lognorm: return kLogNormalNames;
    case Distribution::empirical: return {};
  }
  return {};
}

std::optional<double> get_parameter(const Params& params, std::string_view name) {
  const Field* field = find_field(name);
  if (field == nullptr) return std::nullopt;
  return params.*(field->member);
}

bool set_parameter(Params& params, std::string_view name, double value) {
  const Field* field = find_field(name);
  if (field == nullptr) return false;
  params.*(field->member) = value;
  return true;
}

std::string validate(Distribution distribution, const Params& params) {
  for (const std::string_view name : parameter_names(distribution)) {
    const double value = *get_parameter(params, name);
    std::string problem = name == "loc" ? check_finite(name, value) : check_positive(name, value);
    if (!problem.empty()) return problem;
  }
  return "";
}

}  // namespace erm::calibration
