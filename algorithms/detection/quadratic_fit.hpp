#pragma once
// Least-squares quadratic through n equally spaced samples y(1..n), as the detector fits the
// last M errors (METHOD.md section 4). Solved in a basis of polynomials orthogonal over the
// sample points (centred abscissa u = i - (n+1)/2): each coefficient is one dot product, with
// no normal-equation matrix to invert and no loss of precision to large powers of i.

#include <cstddef>

#include "hal/base/ring_buffer.hpp"

namespace erm::detection {

class QuadraticFit {
 public:
  // Sums over the sample points depend only on n: computed once. Requires n >= 3.
  explicit QuadraticFit(std::size_t n = 3) noexcept;

  std::size_t points() const noexcept { return n_; }

  // Fits y(i) = samples[i - 1], i = 1..n, samples.size() == n (checked by the caller).
  void fit(const base::IRingBuffer<double>& samples) noexcept;

  // The fitted polynomial at abscissa i (1-based; i > n extrapolates).
  double at(double i) const noexcept;

  // Power-basis coefficients of f(i) = b0 + b1 i + b2 i^2, for reports and tests.
  double b0() const noexcept;
  double b1() const noexcept;
  double b2() const noexcept { return g2_; }

 private:
  std::size_t n_;
  double centre_;                          // (n + 1) / 2
  double sum_u2_;                          // sum of u^2         = n (n^2 - 1) / 12
  double sum_p2_sq_;                       // sum of (u^2 - sum_u2/n)^2
  double g0_ = 0.0, g1_ = 0.0, g2_ = 0.0;  // coefficients on 1, u, u^2 - sum_u2/n
};

}  // namespace erm::detection
