#pragma once
// What a MAP fit of the kernel hyperparameters maximises, and within which bounds. Shared by
// the offline fit (gp_hyperparameters.hpp: Eigen + NLopt, allocating, several starts) and the
// tick-path fit (gp_tick_fit.hpp: bounded, allocation-free, one warm start).
//
// Objective: log p(y | X, theta) + log p(l_1) + ... + log p(l_Dim) + log p(sf2), with
// BoTorch's default Gamma priors on the length-scales and the outputscale (optional). As in
// GPyTorch, the priors are densities of the hyperparameters themselves (no Jacobian of the
// log transform), so the optimum does not depend on the parameterisation. Both fits search
// theta = (log l_1, ..., log l_Dim, log sf2) inside the bounds.

#include <cmath>

#include "hal/base/status.hpp"

namespace erm::gp {

// Gamma(concentration a, rate b): density b^a x^(a-1) e^(-b x) / Gamma(a), mode (a-1)/b.
struct GammaPrior {
  double concentration;
  double rate;
};

// log of the Gamma(a, b) density at v > 0, and its derivative w.r.t. log v.
struct GammaLogDensity {
  double value;
  double d_log;
};

inline GammaLogDensity log_density(const GammaPrior& prior, double v) noexcept {
  const double a = prior.concentration;
  const double b = prior.rate;
  return {a * std::log(b) - std::lgamma(a) + (a - 1.0) * std::log(v) - b * v, (a - 1.0) - b * v};
}

struct FitOptions {
  bool use_priors = true;
  GammaPrior length_scale_prior{3.0, 6.0};      // BoTorch's default, mode 1/3
  GammaPrior signal_variance_prior{2.0, 0.15};  // BoTorch's outputscale prior, mode 6.7
  double min_length_scale = 1e-2;
  double max_length_scale = 1e1;
  double min_signal_variance = 1e-6;
  double max_signal_variance = 1e2;
  int max_evaluations_per_start = 200;  // the offline fit's NLopt budget (the tick fit has its own)
};

// invalid_argument unless every bound is finite, > 0 and below its upper bound, the offline
// budget is > 0 and, when used, both priors have finite positive parameters.
inline base::Status validate(const FitOptions& o) noexcept {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto prior_ok = [&](const GammaPrior& p) {
    return positive(p.concentration) && positive(p.rate);
  };
  const bool valid =
      positive(o.min_length_scale) && positive(o.max_length_scale) &&
      o.min_length_scale < o.max_length_scale && positive(o.min_signal_variance) &&
      positive(o.max_signal_variance) && o.min_signal_variance < o.max_signal_variance &&
      o.max_evaluations_per_start > 0 &&
      (!o.use_priors || (prior_ok(o.length_scale_prior) && prior_ok(o.signal_variance_prior)));
  return valid ? base::Status::ok : base::Status::invalid_argument;
}

}  // namespace erm::gp
