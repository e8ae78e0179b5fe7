#pragma once
// The distribution families a ULe can be calibrated from, and their parameters in SciPy's
// parametrisation (shape parameters, then loc and scale: x' = (x - loc) / scale).

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace erm::calibration {

enum class Distribution {
  burr3,      // SciPy `burr`   (Burr Type III), the paper's choice
  burr12,     // SciPy `burr12` (Burr Type XII)
  lognorm,    // SciPy `lognorm`
  empirical,  // the sample's own quantiles; no parameters, no likelihood
};

// The families `fit_auto` chooses among.
inline constexpr Distribution kParametricFamilies[] = {Distribution::burr3, Distribution::burr12,
                                                       Distribution::lognorm};

std::optional<Distribution> parse_distribution(std::string_view name);  // "burr3", "burr12", ...
std::string_view to_string(Distribution distribution);

// One struct for every family; a family reads only the fields parameter_names() lists, the
// others stay NaN. Kept flat so the code reads `p.c`, `p.scale` rather than map look-ups.
struct Params {
  double c = kUnset;  // Burr III / XII shape
  double d = kUnset;  // Burr III / XII shape
  double s = kUnset;  // log-normal shape (standard deviation of ln x')
  double loc = kUnset;
  double scale = kUnset;

  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
};

// In SciPy's order, for printing and parsing: {"c","d","loc","scale"}, {"s","loc","scale"}, {}.
std::span<const std::string_view> parameter_names(Distribution distribution);

// Access by name ("c", "d", "s", "loc", "scale"); nullopt / false for an unknown name.
std::optional<double> get_parameter(const Params& params, std::string_view name);
bool set_parameter(Params& params, std::string_view name, double value);

// "" when `params` describe a proper distribution of `distribution`, else one message naming
// the first bad field and its value, e.g. "scale must be > 0 (got -1)".
std::string validate(Distribution distribution, const Params& params);

}  // namespace erm::calibration
