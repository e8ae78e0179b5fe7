#include "runtime/executive/detector_arming.hpp"

#include <algorithm>
#include <cmath>

namespace erm::executive {

const char* validate(const ArmingConfig& c) noexcept {
  if (!(std::isfinite(c.min_speed_mps) && c.min_speed_mps >= 0.0)) return "arming.min_speed_mps must be finite and >= 0";
  if (!(std::isfinite(c.max_speed_spread_mps) && c.max_speed_spread_mps > 0.0))
    return "arming.max_speed_spread_mps must be finite and > 0";
  return "";
}

void DetectorArming::configure(const ArmingConfig& config, std::size_t window_ticks) noexcept {
  config_ = config;
  window_ticks_ = std::clamp<std::size_t>(window_ticks, 1, kMaxWindow);
  reset();
}

void DetectorArming::reset() noexcept {
  speeds_.clear();
  armed_ = !config_.require_steady;
}

bool DetectorArming::observe(bool policy_drives, double speed_mps) noexcept {
  if (!config_.require_steady) return armed_ = true;
  const bool steady_tick = policy_drives && std::isfinite(speed_mps) && speed_mps >= config_.min_speed_mps;
  if (!steady_tick) {
    reset();
    return armed_;
  }
  if (speeds_.size() == window_ticks_) {
    double oldest = 0.0;
    (void)speeds_.try_pop(oldest);
  }
  (void)speeds_.push(speed_mps);
  if (speeds_.size() < window_ticks_) return armed_ = false;
  double lo = speeds_[0], hi = speeds_[0];
  for (std::size_t k = 1; k < speeds_.size(); ++k) {
    lo = std::min(lo, speeds_[k]);
    hi = std::max(hi, speeds_[k]);
  }
  return armed_ = hi - lo <= config_.max_speed_spread_mps;
}

}  // namespace erm::executive
