#include "algorithms/calibration/block_maxima.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace erm::calibration {

double Gumbel::cdf(double x) const { return std::exp(-std::exp(-(x - location) / scale)); }

double Gumbel::quantile(double q) const { return location - scale * std::log(-std::log(q)); }

// The profile score in beta: g(beta) = beta - mean + sum x w / sum w, w = exp(-(x - min) / beta)
// (shifted by the minimum: every w <= 1, no overflow). Near 0 it tends to min - mean < 0, for
// large beta it grows like beta, so its root is bracketed and found by bisection.
static double score(std::span<const double> x, double mean, double lo, double beta) {
  double sw = 0.0, sxw = 0.0;
  for (double v : x) {
    const double w = std::exp(-(v - lo) / beta);
    sw += w;
    sxw += v * w;
  }
  return beta - mean + sxw / sw;
}

Result<Gumbel> fit_gumbel(std::span<const double> x) {
  if (x.size() < 3) return Error{"need at least 3 maxima, got " + std::to_string(x.size())};
  for (double v : x)
    if (!std::isfinite(v)) return Error{"a maximum is not finite"};
  const auto [lo_it, hi_it] = std::minmax_element(x.begin(), x.end());
  const double lo = *lo_it, top = *hi_it;
  if (!(top > lo)) return Error{"all maxima are equal (" + std::to_string(top) + ")"};
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double a = 1e-9 * (top - lo), b = top - lo;  // score(a) < 0; widen b until score(b) > 0
  while (score(x, mean, lo, b) <= 0.0) b *= 2.0;
  for (int i = 0; i < 200 && b - a > 1e-12 * b; ++i) {
    const double m = 0.5 * (a + b);
    (score(x, mean, lo, m) < 0.0 ? a : b) = m;
  }
  const double beta = 0.5 * (a + b);
  double sw = 0.0;
  for (double v : x) sw += std::exp(-(v - lo) / beta);
  const double mu = lo - beta * std::log(sw / static_cast<double>(x.size()));
  return Gumbel{mu, beta};
}

Result<double> level_for_rate(const Gumbel& fit, double rate_per_hour, double block_hours) {
  if (!(rate_per_hour > 0.0) || !std::isfinite(rate_per_hour)) return Error{"rate_per_hour must be > 0"};
  if (!(block_hours > 0.0) || !std::isfinite(block_hours)) return Error{"block_hours must be > 0"};
  const double p = std::min(0.5, rate_per_hour * block_hours);
  return fit.quantile(1.0 - p);
}

}  // namespace erm::calibration
