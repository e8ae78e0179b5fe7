#include "algorithms/detection/emergency_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace erm::detection {

base::Status validate(const DetectorConfig& c) noexcept {
  const bool ok = c.window_size >= 3 && c.window_size <= EmergencyDetector::kMaxWindow &&
                  c.confirm_steps >= 1 && c.confirm_steps <= c.horizon_steps &&
                  c.horizon_steps <= EmergencyDetector::kMaxHorizon && std::isfinite(c.ule) &&
                  c.median_window % 2 == 1 && c.median_window <= EmergencyDetector::kMaxMedianWindow &&
                  c.persistence_count >= 1 && c.persistence_count <= c.persistence_window &&
                  c.persistence_window <= c.window_size &&
                  (c.rule == DetectionRule::extrapolate || c.rule == DetectionRule::persistence);
  return ok ? base::Status::ok : base::Status::invalid_argument;
}

EmergencyDetector::EmergencyDetector() noexcept : fit_(config_.window_size) {}

base::Status EmergencyDetector::configure(const DetectorConfig& config) noexcept {
  if (const auto status = validate(config); status != base::Status::ok) return status;
  config_ = config;
  fit_ = QuadraticFit(config.window_size);
  reset();
  return base::Status::ok;
}

// Keeps exactly the newest `n` of a ring that holds more, so that index 0 is the oldest of them.
template <class Ring>
static void push_keeping(Ring& ring, std::size_t n, double value) noexcept {
  if (ring.size() == n) {
    double dropped = 0.0;
    (void)ring.try_pop(dropped);
  }
  (void)ring.push(value);
}

double EmergencyDetector::filtered() const noexcept {
  std::array<double, kMaxMedianWindow> sorted{};
  const std::size_t w = raw_.size();
  for (std::size_t i = 0; i < w; ++i) sorted[i] = raw_[i];
  std::sort(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(w));  // W <= 9: a handful of compares
  return sorted[w / 2];
}

double EmergencyDetector::statistic() const noexcept {
  if (config_.rule == DetectionRule::persistence) {
    // The k-th largest of the last n: at least k of them exceed ULe exactly when it does.
    std::array<double, kMaxWindow> last{};
    const std::size_t n = config_.persistence_window;
    for (std::size_t i = 0; i < n; ++i) last[i] = window_[window_.size() - n + i];
    const auto kth = last.begin() + static_cast<std::ptrdiff_t>(config_.persistence_count - 1);
    std::nth_element(last.begin(), kth, last.begin() + static_cast<std::ptrdiff_t>(n), std::greater<>());
    return *kth;
  }
  const auto m = static_cast<double>(config_.window_size);
  const auto k = static_cast<double>(config_.horizon_steps);
  double lowest = fit_.at(m + k);
  for (std::size_t j = 1; j < config_.confirm_steps; ++j) {
    lowest = std::min(lowest, fit_.at(m + k - static_cast<double>(j)));
  }
  return lowest;
}

base::Result<Detection> EmergencyDetector::step(double error) noexcept {
  if (!std::isfinite(error)) return base::Status::not_finite;
  if (error < -kMaxError || error > kMaxError) return base::Status::invalid_argument;
  push_keeping(raw_, config_.median_window, error);
  if (raw_.size() < config_.median_window) return Detection{};
  push_keeping(window_, config_.window_size, filtered());
  if (window_.size() < config_.window_size) return Detection{};

  if (config_.rule == DetectionRule::extrapolate) fit_.fit(window_);
  const double margin = statistic() - config_.ule;
  return Detection{true, margin > 0.0, margin};
}

}  // namespace erm::detection
