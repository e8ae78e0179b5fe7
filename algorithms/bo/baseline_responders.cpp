#include "algorithms/bo/baseline_responders.hpp"

#include <cmath>

namespace erm::bo {

ResponseStep RandomResponder::step(double error, hal::Action) noexcept {
  if (!std::isfinite(error)) return kNotFiniteStep;  // no draw: the sequence goes on at the next step
  const double a1 = rng_.uniform();
  const double a2 = rng_.uniform();
  return {hal::sanitize({a1, a2}), base::Status::ok};
}

ResponseStep FixedActionResponder::step(double error, hal::Action) noexcept {
  if (!std::isfinite(error)) return kNotFiniteStep;
  return {action_, base::Status::ok};
}

ResponseStep NoActionResponder::step(double error, hal::Action policy_action) noexcept {
  if (!std::isfinite(error)) return kNotFiniteStep;
  return {hal::sanitize(policy_action), base::Status::ok};
}

}  // namespace erm::bo
