#pragma once
// A threshold for a rate of exceedances per hour, not per sample (issue 28). The paper's ULe is
// the rho = 0.995 quantile of the nominal e_t, and a detector that tests every tick against it
// fires on most drives. What a vehicle needs is a false-alarm rate per hour of driving, which is
// a statement about the largest value a drive produces: fit the block maxima (one per nominal
// drive, of the detector's own statistic) with a Gumbel distribution -- the extreme-value limit
// of light-tailed maxima, two parameters, stable on a few hundred blocks -- and take the level
// that a drive's maximum exceeds with probability rate x drive length.

#include <span>

#include "algorithms/calibration/result.hpp"

namespace erm::calibration {

struct Gumbel {
  double location = 0.0;  // mu
  double scale = 1.0;     // beta > 0
  double cdf(double x) const;
  double quantile(double q) const;  // q in (0, 1)
};

// Maximum-likelihood fit (the score equations solved for beta by bisection, then mu in closed
// form). Needs at least 3 finite maxima, not all equal.
Result<Gumbel> fit_gumbel(std::span<const double> maxima);

// The level a block's maximum exceeds with probability `rate_per_hour * block_hours` (at most
// 0.5: a rate that high is not an extreme any more). `block_hours` > 0, `rate_per_hour` > 0.
Result<double> level_for_rate(const Gumbel& fit, double rate_per_hour, double block_hours);

}  // namespace erm::calibration
