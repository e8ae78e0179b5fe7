#pragma once
// Order statistics of a sample, as the benchmarks and reports print them.

#include <cstddef>
#include <vector>

namespace erm::cli {

struct Summary {
  std::size_t n = 0;
  double min = 0.0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  double mean = 0.0;
};

// Quantile q in [0, 1] with linear interpolation between order statistics (NumPy's default).
// `sorted` must be ascending and non-empty.
double quantile_sorted(const std::vector<double>& sorted, double q);

Summary summarize(std::vector<double> values);  // empty input -> all zero, n = 0

}  // namespace erm::cli
