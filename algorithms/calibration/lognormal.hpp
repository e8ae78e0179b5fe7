#pragma once
// The log-normal distribution, as SciPy's `lognorm`:
// F(x) = Phi(ln(x') / s) with x' = (x - loc) / scale.

namespace erm::calibration {

struct LogNormal {
  double s;
  double loc;
  double scale;

  double logpdf(double x) const;  // -inf outside the support
  double pdf(double x) const;
  double cdf(double x) const;
  double ppf(double q) const;  // the quantile; NaN for q outside [0, 1]
};

}  // namespace erm::calibration
