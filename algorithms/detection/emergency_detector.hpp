#pragma once
// Emergency detection (METHOD.md section 4): keep the last M errors e_t, fit a quadratic,
// extrapolate K ticks ahead, and fire when the last q extrapolated values all exceed ULe.
// A rising error that is about to cross the threshold fires before it does.
//
// Beyond the paper (issue 28; docs/report/detector.md), two choices the study measured, both
// off in the default configuration, which is the paper's rule:
//   - a running median of the last W errors before the rule: an obstacle's rise lasts seconds,
//     a lamp post's spike two or three ticks, and a median of 5 removes the spike;
//   - the rule `persistence`: fire when k of the last n (filtered) errors exceed ULe, instead
//     of extrapolating. The extrapolation amplifies tick-to-tick change 2-3x; persistence
//     asks the level itself to stay high.
// Every rule is "statistic > ULe" for a statistic of the (filtered) window: the margin reports
// statistic - ULe, so a threshold can be calibrated on the statistic's nominal maxima.

#include <cstddef>
#include <cstdint>

#include "algorithms/detection/quadratic_fit.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/base/status.hpp"

namespace erm::detection {

// A ULe no extrapolated e_t reaches (e_t is at most 12288, METHOD.md D1; a quadratic over M
// of them, K ticks ahead, stays far below): the detector never fires. Test 2's setting, where
// the test bench's manual trigger starts every response.
inline constexpr double kUleNeverFires = 1e12;

enum class DetectionRule : std::uint8_t {
  extrapolate,  // the paper's: min of the last q of K extrapolated values > ULe
  persistence,  // k of the last n values > ULe (the k-th largest of them > ULe)
};

struct DetectorConfig {
  std::size_t window_size = 15;   // M: errors in the fit
  std::size_t horizon_steps = 7;  // K: ticks extrapolated ahead
  std::size_t confirm_steps = 3;  // q: last extrapolated values that must all exceed ULe
  double ule = 35.0;              // ULe on e_t (summed squared error on [0, 1]); per location
  // Beyond the paper; the defaults are its rule.
  std::size_t median_window = 1;  // W: errors pass a running median of the last W (odd; 1 = none)
  DetectionRule rule = DetectionRule::extrapolate;
  std::size_t persistence_count = 3;   // k (persistence)
  std::size_t persistence_window = 3;  // n (persistence): k <= n <= M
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
  static constexpr std::size_t kMaxMedianWindow = 9;
  static constexpr double kMaxError = kMaxReconstructionError;

  EmergencyDetector() noexcept;  // default DetectorConfig

  // invalid_argument (and the previous configuration kept) unless 3 <= M <= kMaxWindow,
  // 1 <= q <= K <= kMaxHorizon, ULe finite, W odd and <= kMaxMedianWindow, 1 <= k <= n <= M.
  // Clears the window.
  base::Status configure(const DetectorConfig& config) noexcept;
  const DetectorConfig& config() const noexcept { return config_; }

  // One tick. The input is e_t (whole frame or a region) or a residual of it against a nominal
  // baseline (nominal_baseline.hpp), so it may be negative. Refused and not stored: a
  // non-finite value (not_finite), or one beyond +-kMaxError that no pair of 8-bit images can
  // produce (invalid_argument; the supervisor checks e_t's own range [0, kMaxError]).
  base::Result<Detection> step(double error) noexcept;

  // Forget the window (re-arming after a response is the supervisor's rule).
  void reset() noexcept {
    window_.clear();
    raw_.clear();
  }

  // The last M values the rule sees: the errors after the median (the errors themselves when W = 1).
  const base::IRingBuffer<double>& window() const noexcept { return window_; }
  const QuadraticFit& fit() const noexcept { return fit_; }

 private:
  double filtered() const noexcept;   // the median of raw_
  double statistic() const noexcept;  // the rule's, over the full window

  DetectorConfig config_;
  base::RingBuffer<double, kMaxMedianWindow> raw_;  // the last W errors, for the median
  base::RingBuffer<double, kMaxWindow> window_;
  QuadraticFit fit_;
};

base::Status validate(const DetectorConfig& config) noexcept;

}  // namespace erm::detection
