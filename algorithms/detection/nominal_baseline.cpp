#include "algorithms/detection/nominal_baseline.hpp"

#include <algorithm>
#include <cmath>

namespace erm::detection {

base::Status NominalBaseline::configure(double start_m, double bin_m, std::span<const double> centre,
                                        std::span<const double> spread, double loop_length_m) noexcept {
  const std::size_t n = centre.size();
  bool ok = n >= 1 && n <= kMaxBins && spread.size() == n && std::isfinite(start_m) && std::isfinite(bin_m) &&
            bin_m > 0.0 && std::isfinite(loop_length_m) && loop_length_m >= 0.0;
  for (std::size_t i = 0; ok && i < n; ++i) ok = std::isfinite(centre[i]) && std::isfinite(spread[i]) && spread[i] > 0.0;
  if (!ok) return base::Status::invalid_argument;
  start_m_ = start_m;
  bin_m_ = bin_m;
  loop_length_m_ = loop_length_m;
  bins_ = n;
  for (std::size_t i = 0; i < n; ++i) {
    centre_[i] = centre[i];
    spread_[i] = std::max(spread[i], kMinSpread);
  }
  return base::Status::ok;
}

std::size_t NominalBaseline::bin_at(double s_m) const noexcept {
  double offset = s_m - start_m_;
  if (loop_length_m_ > 0.0) {
    // The shorter way round: a place just before start_m is before it, not a lap later.
    offset = std::fmod(offset, loop_length_m_);
    if (offset < -0.5 * loop_length_m_) offset += loop_length_m_;
    if (offset > 0.5 * loop_length_m_) offset -= loop_length_m_;
  }
  const double bin = std::floor(offset / bin_m_);
  if (!(bin > 0.0)) return 0;  // before the table, or NaN
  return std::min(bins_ - 1, static_cast<std::size_t>(std::min(bin, static_cast<double>(kMaxBins))));
}

base::Result<double> NominalBaseline::residual(double error, double s_m) const noexcept {
  if (bins_ == 0) return base::Status::not_ready;
  if (!std::isfinite(error)) return base::Status::not_finite;
  const std::size_t b = bin_at(s_m);
  return (error - centre_[b]) / spread_[b];
}

}  // namespace erm::detection
