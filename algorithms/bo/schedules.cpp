#include "algorithms/bo/schedules.hpp"

#include <algorithm>
#include <cmath>

namespace erm::bo {

double AgePenalty::operator()(std::size_t tau) const noexcept {
  if (custom != nullptr) return custom(tau);
  return log_gain * std::log(static_cast<double>(std::max<std::size_t>(tau, 1))) + offset;
}

double ExplorationSchedule::operator()(std::size_t t) const noexcept {
  if (custom != nullptr) return std::max(0.0, custom(t));
  const double td = static_cast<double>(t);
  return std::max(beta_k, beta_0 - curvature * td * td);
}

base::Status validate(const AgePenalty& p) noexcept {
  return std::isfinite(p.log_gain) && std::isfinite(p.offset) ? base::Status::ok : base::Status::invalid_argument;
}

base::Status validate(const ExplorationSchedule& s) noexcept {
  const bool ok = std::isfinite(s.beta_0) && std::isfinite(s.curvature) && std::isfinite(s.beta_k) &&
                  s.beta_k >= 0.0;
  return ok ? base::Status::ok : base::Status::invalid_argument;
}

}  // namespace erm::bo
