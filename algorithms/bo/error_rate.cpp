#include "algorithms/bo/error_rate.hpp"

#include <algorithm>
#include <cmath>

#include "algorithms/detection/quadratic_fit.hpp"

namespace erm::bo {

const char* to_string(Smoothing smoothing) noexcept {
  switch (smoothing) {
    case Smoothing::none: return "none";
    case Smoothing::moving_average: return "moving_average";
    case Smoothing::exponential: return "exponential";
    case Smoothing::savitzky_golay: return "savitzky_golay";
  }
  return "unknown";
}

base::Status validate(const SmoothingConfig& c) noexcept {
  bool ok = c.window <= ErrorRateFilter::kMaxWindow;
  switch (c.kind) {
    case Smoothing::none: break;
    case Smoothing::moving_average: ok = ok && c.window >= 1; break;
    case Smoothing::exponential: ok = ok && std::isfinite(c.alpha) && c.alpha > 0.0 && c.alpha <= 1.0; break;
    case Smoothing::savitzky_golay: ok = ok && c.window >= 3; break;
    default: ok = false;
  }
  return ok ? base::Status::ok : base::Status::invalid_argument;
}

base::Status ErrorRateFilter::configure(const SmoothingConfig& config) noexcept {
  if (validate(config) != base::Status::ok) return base::Status::invalid_argument;
  config_ = config;
  reset();
  return base::Status::ok;
}

void ErrorRateFilter::reset() noexcept {
  recent_.clear();
  count_ = 0;
  smoothed_ = previous_smoothed_ = 0.0;
}

base::Status ErrorRateFilter::push(double error) noexcept {
  if (!std::isfinite(error)) return base::Status::not_finite;
  (void)recent_.push(error);
  ++count_;
  previous_smoothed_ = smoothed_;
  smoothed_ = smooth_newest();
  return base::Status::ok;
}

base::Result<double> ErrorRateFilter::rate() const noexcept {
  if (count_ < 2) return base::Status::not_ready;
  return smoothed_ - previous_smoothed_;
}

// While fewer errors than the window exist, the filters use what there is (a moving average
// of fewer points; Savitzky-Golay falls back to that until it has three).
double ErrorRateFilter::smooth_newest() const noexcept {
  const std::size_t have = recent_.size();
  const double newest = recent_.back();
  switch (config_.kind) {
    case Smoothing::none: return newest;
    case Smoothing::exponential:
      return count_ == 1 ? newest : config_.alpha * newest + (1.0 - config_.alpha) * smoothed_;
    case Smoothing::savitzky_golay:
      if (have >= config_.window) {
        base::RingBuffer<double, kMaxWindow> window;
        for (std::size_t k = have - config_.window; k < have; ++k) (void)window.push(recent_[k]);
        detection::QuadraticFit fit(config_.window);
        fit.fit(window);
        return fit.at(static_cast<double>(config_.window));
      }
      [[fallthrough]];
    case Smoothing::moving_average: {
      const std::size_t n = std::min(have, config_.window);
      double sum = 0.0;
      for (std::size_t k = have - n; k < have; ++k) sum += recent_[k];
      return sum / static_cast<double>(n);
    }
  }
  return newest;
}

}  // namespace erm::bo
