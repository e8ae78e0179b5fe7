#pragma once
// The standard normal distribution, which the log-normal family is built on.

namespace erm::calibration {

// Phi(x), accurate in relative terms in the lower tail (through std::erfc).
double normal_cdf(double x);

// Phi^-1(p) to ~1e-15 relative; -inf at 0, +inf at 1, NaN outside [0, 1].
double normal_quantile(double p);

}  // namespace erm::calibration
