#include "algorithms/calibration/lognormal.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "algorithms/calibration/normal.hpp"

namespace erm::calibration {

double LogNormal::logpdf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return std::numeric_limits<double>::quiet_NaN();
  if (z <= 0.0) return -std::numeric_limits<double>::infinity();
  const double log_z = std::log(z);
  const double t = log_z / s;
  return -0.5 * t * t - log_z - std::log(s * scale) - 0.5 * std::log(2.0 * std::numbers::pi);
}

double LogNormal::pdf(double x) const { return std::exp(logpdf(x)); }

double LogNormal::cdf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return std::numeric_limits<double>::quiet_NaN();
  if (z <= 0.0) return 0.0;
  return normal_cdf(std::log(z) / s);
}

double LogNormal::ppf(double q) const { return loc + scale * std::exp(s * normal_quantile(q)); }

}  // namespace erm::calibration
