#include "algorithms/detection/emergency_detector.hpp"

#include <algorithm>
#include <cmath>

namespace erm::detection {

base::Status validate(const DetectorConfig& c) noexcept {
  const bool ok = c.window_size >= 3 && c.window_size <= EmergencyDetector::kMaxWindow &&
                  c.confirm_steps >= 1 && c.confirm_steps <= c.horizon_steps &&
                  c.horizon_steps <= EmergencyDetector::kMaxHorizon && std::isfinite(c.ule);
  return ok ? base::Status::ok : base::Status::invalid_argument;
}

EmergencyDetector::EmergencyDetector() noexcept : fit_(config_.window_size) {}

base::Status EmergencyDetector::configure(const DetectorConfig& config) noexcept {
  if (const auto status = validate(config); status != base::Status::ok) return status;
  config_ = config;
  fit_ = QuadraticFit(config.window_size);
  window_.clear();
  return base::Status::ok;
}

base::Result<Detection> EmergencyDetector::step(double error) noexcept {
  if (!std::isfinite(error)) return base::Status::not_finite;
  if (error < 0.0 || error > kMaxError) return base::Status::invalid_argument;
  // The ring holds kMaxWindow; keep exactly the newest M so that index 0 is e_(t-M+1).
  if (window_.size() == config_.window_size) {
    double dropped = 0.0;
    (void)window_.try_pop(dropped);
  }
  (void)window_.push(error);
  if (window_.size() < config_.window_size) return Detection{};

  fit_.fit(window_);
  const auto m = static_cast<double>(config_.window_size);
  const auto k = static_cast<double>(config_.horizon_steps);
  double lowest = fit_.at(m + k);
  for (std::size_t j = 1; j < config_.confirm_steps; ++j) {
    lowest = std::min(lowest, fit_.at(m + k - static_cast<double>(j)));
  }
  const double margin = lowest - config_.ule;
  return Detection{true, margin > 0.0, margin};
}

}  // namespace erm::detection
