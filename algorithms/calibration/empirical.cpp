#include "algorithms/calibration/empirical.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace erm::calibration {

double empirical_quantile(std::span<const double> sorted, double rho) {
  const double h = static_cast<double>(sorted.size() - 1) * rho;
  const double below = std::floor(h);
  const auto lo = static_cast<std::size_t>(below);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - below) * (sorted[hi] - sorted[lo]);
}

}  // namespace erm::calibration
