#pragma once
// Burr Type III and Type XII distributions, as SciPy's `burr` and `burr12`, with loc and scale.
// Both are evaluated in log space: for the paper's c ~ 17, x'^(-c) overflows a double long
// before the density itself leaves the representable range.

namespace erm::calibration {

// ln(1 + e^t) without overflow for large t and without losing e^t for very negative t.
// The Burr laws are built from ln(1 + x'^-c) = softplus(-c ln x') and ln(1 + x'^c) =
// softplus(c ln x'), which keeps x'^(+-c) itself out of the arithmetic.
double softplus(double t);

// F(x') = (1 + x'^-c)^-d for x' = (x - loc) / scale > 0.
struct Burr3 {
  double c;
  double d;
  double loc;
  double scale;

  double logpdf(double x) const;  // -inf outside the support
  double pdf(double x) const;
  double logcdf(double x) const;  // -d ln(1 + x'^-c): linear in d, which lets a fit solve for d
  double cdf(double x) const;
  double ppf(double q) const;  // the quantile; NaN for q outside [0, 1]
};

// F(x') = 1 - (1 + x'^c)^-d for x' = (x - loc) / scale > 0.
struct Burr12 {
  double c;
  double d;
  double loc;
  double scale;

  double logpdf(double x) const;  // -inf outside the support
  double pdf(double x) const;
  double logsf(
      double x) const;  // ln(1 - F) = -d ln(1 + x'^c): linear in d, which lets a fit solve for d
  double cdf(double x) const;
  double ppf(double q) const;  // the quantile; NaN for q outside [0, 1]
};

}  // namespace erm::calibration
