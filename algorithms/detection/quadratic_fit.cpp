#include "algorithms/detection/quadratic_fit.hpp"

namespace erm::detection {

QuadraticFit::QuadraticFit(std::size_t n) noexcept : n_(n) {
  const double nn = static_cast<double>(n);
  centre_ = 0.5 * (nn + 1.0);
  sum_u2_ = nn * (nn * nn - 1.0) / 12.0;
  const double sum_u4 = nn * (nn * nn - 1.0) * (3.0 * nn * nn - 7.0) / 240.0;
  sum_p2_sq_ = sum_u4 - sum_u2_ * sum_u2_ / nn;
}

void QuadraticFit::fit(const base::IRingBuffer<double>& samples) noexcept {
  const double mean_u2 = sum_u2_ / static_cast<double>(n_);
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (std::size_t k = 0; k < n_; ++k) {
    const double u = static_cast<double>(k + 1) - centre_;
    const double y = samples[k];
    s0 += y;
    s1 += u * y;
    s2 += (u * u - mean_u2) * y;
  }
  g0_ = s0 / static_cast<double>(n_);
  g1_ = s1 / sum_u2_;
  g2_ = s2 / sum_p2_sq_;
}

double QuadraticFit::at(double i) const noexcept {
  const double u = i - centre_;
  return g0_ + g1_ * u + g2_ * (u * u - sum_u2_ / static_cast<double>(n_));
}

// f = a0 + g1 u + g2 u^2 with a0 = g0 - g2 mean_u2, and u = i - c.
double QuadraticFit::b0() const noexcept {
  const double a0 = g0_ - g2_ * sum_u2_ / static_cast<double>(n_);
  return a0 - g1_ * centre_ + g2_ * centre_ * centre_;
}

double QuadraticFit::b1() const noexcept { return g1_ - 2.0 * g2_ * centre_; }

}  // namespace erm::detection
