#pragma once
// Maximum-a-posteriori fit of the kernel hyperparameters (every length-scale and the signal
// variance) to a data set. METHOD.md section 5 decides a fixed length-scale on the tick path;
// this is the option outside it: it allocates, and uses Eigen and NLopt (in the .cpp only).
// It is also the reference for the bounded, allocation-free tick-path fit (gp_tick_fit.hpp).
//
// The observation noise stays as configured, and so does a fixed mean. With
// MeanKind::ml_constant the mean is profiled out: at every theta it takes its ML value
// m(theta) = 1^T A^-1 y / 1^T A^-1 1, which is the joint MAP over (theta, m) with a flat prior
// on m (BoTorch's ConstantMean has none). The gradient keeps its fixed-mean form at m(theta):
// d/dm of the likelihood is zero there, so m's own change with theta drops out.
//
// Objective and priors: gp_fit_options.hpp. It is maximised by NLopt's L-BFGS over
// theta = (log l_1, ..., log l_Dim, log sf2) inside the bounds, with analytic gradients, from
// a few deterministic starts; the best end point wins.
//
// Instantiated for Dim = 2 (gp_hyperparameters.cpp).

#include <array>
#include <cstddef>
#include <span>

#include "algorithms/gp/gp_config.hpp"
#include "algorithms/gp/gp_fit_options.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

// The objective at one configuration, and its gradient w.r.t.
// theta = (log l_1, ..., log l_Dim, log sf2).
template <std::size_t Dim>
struct MapObjective {
  double value = 0.0;                    // log marginal likelihood + log priors (if used)
  double log_marginal_likelihood = 0.0;  // log p(y | X, theta)
  double mean = 0.0;                     // the constant mean it was evaluated at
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
