#pragma once
// Emergency detection (METHOD.md section 4): keep the last M errors e_t, fit a quadratic,
// extrapolate K ticks ahead, and fire when the last q extrapolated values all exceed ULe.
// A rising error that is about to cross the threshold fires before it does.

#include <cstddef>

#include "algorithms/detection/quadratic_fit.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/base/status.hpp"

namespace erm::detection {

// A ULe no extrapolated e_t reaches (e_t is at most 12288, METHOD.md D1; a quadratic over M
// of them, K ticks ahead, stays far below): the detector never fires. Test 2's setting, where
// the test bench's manual trigger starts every response.
inline constexpr double kUleNeverFires = 1e12;

struct DetectorConfig {
  std::size_t window_size = 15;   // M: errors in the fit
  std::size_t horizon_steps = 7;  // K: ticks extrapolated ahead
  std::size_t confirm_steps = 3;  // q: last extrapolated values that must all exceed ULe
  double ule = 35.0;              // ULe on e_t (summed squared error on [0, 1]); per location
};

struct Detection {
  bool ready = false;  // the window is full; before that the detector cannot fire
  bool fired = false;  // an emergency is predicted
  // min over the last q extrapolated values, minus ULe: > 0 exactly when fired (0 when not ready)
  double margin = 0.0;
};

class EmergencyDetector {
 public:
  static constexpr std::size_t kMaxWindow = 64;  // compile-time capacity for M
  static constexpr std::size_t kMaxHorizon = 100;
  static constexpr double kMaxError = kMaxReconstructionError;

  EmergencyDetector() noexcept;  // default DetectorConfig

  // invalid_argument (and the previous configuration kept) unless 3 <= M <= kMaxWindow,
  // 1 <= q <= K <= kMaxHorizon and ULe finite. Clears the window.
  base::Status configure(const DetectorConfig& config) noexcept;
  const DetectorConfig& config() const noexcept { return config_; }

  // One tick. Refused and not stored: a non-finite error (not_finite), or one outside
  // [0, kMaxError] that no pair of 8-bit images can produce (invalid_argument).
  base::Result<Detection> step(double error) noexcept;

  // Forget the window (re-arming after a response is the supervisor's rule).
  void reset() noexcept { window_.clear(); }

  const base::IRingBuffer<double>& window() const noexcept { return window_; }
  const QuadraticFit& fit() const noexcept { return fit_; }

 private:
  DetectorConfig config_;
  base::RingBuffer<double, kMaxWindow> window_;
  QuadraticFit fit_;
};

base::Status validate(const DetectorConfig& config) noexcept;

}  // namespace erm::detection
