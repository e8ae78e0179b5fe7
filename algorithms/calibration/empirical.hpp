#pragma once
// The empirical distribution of the nominal errors: no model, just the sample's own quantiles.

#include <span>

namespace erm::calibration {

// The rho-quantile with linear interpolation between order statistics, NumPy's default
// (Hyndman & Fan type 7): with h = (n - 1) rho and i = floor(h),
//   x[i] + (h - i) (x[i + 1] - x[i]).
// Precondition: `sorted` is non-empty and ascending, 0 <= rho <= 1.
double empirical_quantile(std::span<const double> sorted, double rho);

}  // namespace erm::calibration
