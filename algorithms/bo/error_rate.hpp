#pragma once
// The error-rate the responder minimises (METHOD.md section 5): smooth the errors with a causal
// filter f_s, then take the difference of consecutive smoothed values, e_dot_t = e~_t - e~_(t-1).
// The paper does not name f_s; all four choices here are causal (use only past and present
// errors), as a tick must decide with what it has.

#include <cstddef>
#include <cstdint>

#include "hal/base/ring_buffer.hpp"
#include "hal/base/status.hpp"

namespace erm::bo {

enum class Smoothing : std::uint8_t {
  none,            // e~_t = e_t: the raw one-tick difference; no lag, all the noise
  moving_average,  // mean of the last `window` errors: lag (window - 1) / 2 ticks
  exponential,     // e~_t = alpha e_t + (1 - alpha) e~_(t-1)
  savitzky_golay,  // quadratic least squares over the last `window` errors, at the newest point
};

const char* to_string(Smoothing smoothing) noexcept;

struct SmoothingConfig {
  // Provisional default: a 3-tick moving average divides the variance of a frame's error
  // noise by 3 at a lag of one tick (50 ms); the closed-loop experiments (issue 7) settle it.
  Smoothing kind = Smoothing::moving_average;
  std::size_t window = 3;  // moving_average: >= 1; savitzky_golay: >= 3
  double alpha = 0.5;      // exponential: in (0, 1]
};

base::Status validate(const SmoothingConfig& config) noexcept;

// The error history of one response (the errors before the trigger plus those since) and the
// smoothed values over it. Fixed capacity; older errors than that fall out, which only matters
// to filters whose window is that long.
class ErrorRateFilter {
 public:
  static constexpr std::size_t kMaxWindow = 32;

  // invalid_argument (nothing changed) unless validate(config) is ok and window <= kMaxWindow.
  base::Status configure(const SmoothingConfig& config) noexcept;
  const SmoothingConfig& config() const noexcept { return config_; }

  void reset() noexcept;

  // Appends e_t. not_finite (nothing stored) for NaN or Inf.
  base::Status push(double error) noexcept;

  std::size_t count() const noexcept { return count_; }
  // e~ of the newest error (0 before the first push).
  double smoothed() const noexcept { return smoothed_; }
  // e_dot of the newest error: not_ready until two errors have been pushed.
  base::Result<double> rate() const noexcept;

 private:
  double smooth_newest() const noexcept;

  SmoothingConfig config_{};
  base::RingBuffer<double, kMaxWindow> recent_;
  std::size_t count_ = 0;
  double smoothed_ = 0.0;
  double previous_smoothed_ = 0.0;
};

}  // namespace erm::bo
