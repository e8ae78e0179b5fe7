#pragma once
// A location-conditioned nominal baseline (issue 28): the e_t that nominal driving shows at each
// place along a location's road, learned from nominal drives as the per-location ULe is, so the
// detector can watch how far e_t stands above what this place normally shows rather than above
// one level for the whole location:  residual = (e_t - centre(s)) / spread(s).
// A lamp post that lifts e_t at the same place on every drive is then nominal there.
//
// s is the car's place along its route (the road's arc length; on a vehicle, localisation's).
// The table holds bins of bin_m metres from start_m; a place outside it takes the nearest
// edge bin. Fixed capacity, no heap; configured once, read every tick.

#include <array>
#include <cstddef>
#include <span>

#include "hal/base/status.hpp"

namespace erm::detection {

class NominalBaseline {
 public:
  static constexpr std::size_t kMaxBins = 512;
  static constexpr double kMinSpread = 1e-3;  // a bin's spread is at least this (no division by ~0)

  // invalid_argument (nothing changed) unless 1 <= bins <= kMaxBins, centre and spread of the
  // same length, all finite, bin_m > 0, spreads > 0. loop_length_m > 0 wraps s on a closed
  // road (a route that passes s = 0); 0 for an open one.
  base::Status configure(double start_m, double bin_m, std::span<const double> centre, std::span<const double> spread,
                         double loop_length_m = 0.0) noexcept;
  std::size_t bins() const noexcept { return bins_; }

  // The bin of place s (nearest edge bin outside the table).
  std::size_t bin_at(double s_m) const noexcept;
  // (error - centre) / spread at place s; not_ready before configure, not_finite for a NaN input.
  base::Result<double> residual(double error, double s_m) const noexcept;

 private:
  double start_m_ = 0.0, bin_m_ = 1.0, loop_length_m_ = 0.0;
  std::size_t bins_ = 0;
  std::array<double, kMaxBins> centre_{}, spread_{};
};

}  // namespace erm::detection
