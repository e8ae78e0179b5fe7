#include "algorithms/bo/baseline_responders.hpp"

#include <cmath>

namespace erm::bo {

// The error does not steer a baseline, but a non-finite one is still reported, as by GP-UCB.
namespace {
base::Status check(double error) noexcept {
  return std::isfinite(error) ? base::Status::ok : base::Status::not_finite;
}
}  // namespace

ResponseStep RandomResponder::step(double error, hal::Action) noexcept {
  const double a1 = rng_.uniform();
  const double a2 = rng_.uniform();
  return {hal::sanitize({a1, a2}), check(error)};
}

ResponseStep NoActionResponder::step(double error, hal::Action policy_action) noexcept {
  return {hal::sanitize(policy_action), check(error)};
}

}  // namespace erm::bo
