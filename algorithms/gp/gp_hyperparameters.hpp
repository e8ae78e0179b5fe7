#pragma once
// Maximum-a-posteriori fit of the kernel hyperparameters (every length-scale and the signal
// variance) to a data set. METHOD.md section 5 decides a fixed length-scale on the tick path;
// this is the option outside it: it allocates, and uses Eigen and NLopt (in the .cpp only).
// The observation noise and the prior mean stay as configured.
//
// Objective: log p(y | X, theta) + log p(l_1) + ... + log p(l_Dim) + log p(sf2), with
// BoTorch's default Gamma priors on the length-scales and the outputscale (optional). As in
// GPyTorch, the priors are densities of the hyperparameters themselves (no Jacobian of the
// log transform), so the optimum does not depend on the parameterisation. It is maximised by
// NLopt's L-BFGS over theta = (log l_1, ..., log l_Dim, log sf2) inside the bounds, with
// analytic gradients, from a few deterministic starts; the best end point wins.
//
// Instantiated for Dim = 2 (gp_hyperparameters.cpp).

#include <array>
#include <cstddef>
#include <span>

#include "algorithms/gp/gp_config.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

// Gamma(concentration a, rate b): density b^a x^(a-1) e^(-b x) / Gamma(a), mode (a-1)/b.
struct GammaPrior {
  double concentration;
  double rate;
};

struct FitOptions {
  bool use_priors = true;
  GammaPrior length_scale_prior{3.0, 6.0};      // BoTorch's default, mode 1/3
  GammaPrior signal_variance_prior{2.0, 0.15};  // BoTorch's outputscale prior, mode 6.7
  double min_length_scale = 1e-2;
  double max_length_scale = 1e1;
  double min_signal_variance = 1e-6;
  double max_signal_variance = 1e2;
  int max_evaluations_per_start = 200;
};

// The objective at one configuration, and its gradient w.r.t.
// theta = (log l_1, ..., log l_Dim, log sf2).
template <std::size_t Dim>
struct MapObjective {
  double value = 0.0;                    // log marginal likelihood + log priors (if used)
  double log_marginal_likelihood = 0.0;  // log p(y | X, theta)
  std::array<double, Dim + 1> gradient{};
};

template <std::size_t Dim>
struct FitResult {
  base::Status status = base::Status::ok;
  GpConfig<Dim> config{};         // the initial configuration with the fitted length-scales and sf2
  MapObjective<Dim> objective{};  // at config
};

// Evaluates the objective; -infinity if K + sn2 I is not numerically positive definite.
// Preconditions (fit_hyperparameters checks them): x.size() == y.size(), a valid config.
template <std::size_t Dim>
MapObjective<Dim> map_objective(std::span<const std::array<double, Dim>> x,
                                std::span<const double> y, const GpConfig<Dim>& config,
                                const FitOptions& options);

// Status: size_mismatch (x, y sizes differ), empty (no data), not_finite (a NaN or infinite
// datum), invalid_argument (bad initial config or bounds); otherwise ok with the best fit.
template <std::size_t Dim>
FitResult<Dim> fit_hyperparameters(std::span<const std::array<double, Dim>> x,
                                   std::span<const double> y, const GpConfig<Dim>& initial,
                                   const FitOptions& options = {});

}  // namespace erm::gp
