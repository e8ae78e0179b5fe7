#include "algorithms/calibration/burr.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace erm::calibration {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

}  // namespace

// max(t, 0) + ln(1 + e^-|t|): the same value either side of 0, without a branch, which the
// fits' inner loop would mispredict on every other point.
double softplus(double t) { return std::max(t, 0.0) + std::log1p(std::exp(-std::fabs(t))); }

double Burr3::logpdf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return kNaN;
  if (z <= 0.0) return kMinusInf;
  const double log_z = std::log(z);
  return std::log(c * d / scale) - (c + 1.0) * log_z - (d + 1.0) * softplus(-c * log_z);
}

double Burr3::pdf(double x) const { return std::exp(logpdf(x)); }

double Burr3::logcdf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return kNaN;
  if (z <= 0.0) return kMinusInf;
  return -d * softplus(-c * std::log(z));
}

double Burr3::cdf(double x) const { return std::exp(logcdf(x)); }

double Burr3::ppf(double q) const {
  if (!(q >= 0.0 && q <= 1.0)) return kNaN;
  // x' = (q^(-1/d) - 1)^(-1/c); q^(-1/d) - 1 = expm1(-ln q / d) keeps its digits for q near 1.
  const double z = std::exp(-std::log(std::expm1(-std::log(q) / d)) / c);
  return loc + scale * z;
}

double Burr12::logpdf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return kNaN;
  if (z <= 0.0) return kMinusInf;
  const double log_z = std::log(z);
  return std::log(c * d / scale) + (c - 1.0) * log_z - (d + 1.0) * softplus(c * log_z);
}

double Burr12::pdf(double x) const { return std::exp(logpdf(x)); }

double Burr12::logsf(double x) const {
  const double z = (x - loc) / scale;
  if (std::isnan(z)) return kNaN;
  if (z <= 0.0) return 0.0;
  return -d * softplus(c * std::log(z));
}

double Burr12::cdf(double x) const { return -std::expm1(logsf(x)); }

double Burr12::ppf(double q) const {
  if (!(q >= 0.0 && q <= 1.0)) return kNaN;
  // x' = ((1 - q)^(-1/d) - 1)^(1/c), with log1p/expm1 so that small q keeps its digits.
  const double z = std::exp(std::log(std::expm1(-std::log1p(-q) / d)) / c);
  return loc + scale * z;
}

}  // namespace erm::calibration
