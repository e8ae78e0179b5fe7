#pragma once
// MAP fit of the kernel's length-scales and signal variance on the tick path (METHOD.md
// section 8, D2's option): the objective of gp_fit_options.hpp, maximised over
// theta = (log l_1, ..., log l_Dim, log sf2) inside the bounds by at most max_iterations
// projected quasi-Newton (BFGS) steps from the GP's current hyperparameters. Each step takes
// a backtracking (Armijo) line search of at most kMaxHalvings + 1 trial points; every trial
// reconfigures the GP itself (a refactor, O(n^3 / 6)) and the gradient comes from its factor
// (O(n^3)). So: no heap, no exceptions, at most 2 + max_iterations (kMaxHalvings + 1)
// refactors and 1 + max_iterations gradients.
//
// Unlike the offline fit (gp_hyperparameters.hpp, its reference) it has one start: its
// caller's. The responder warm-starts it from the previous step's fit, whose optimum moves
// little when one point is added and every target ages by one step. The noise and a fixed
// mean stay as configured; with the ML constant the likelihood is profiled over m, as offline.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "algorithms/gp/gaussian_process.hpp"
#include "algorithms/gp/gp_fit_options.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

struct TickFitResult {
  // ok; empty (no data) or invalid_argument (bad options), and then the GP is unchanged.
  base::Status status = base::Status::ok;
  double objective = 0.0;       // at the GP's configuration on return, the best seen
  std::size_t iterations = 0;   // accepted steps
  std::size_t evaluations = 0;  // GP refactors (objective evaluations)
  bool converged = false;       // projected gradient below tolerance (else a bound stopped it)
};

inline constexpr std::size_t kTickFitMaxHalvings = 8;

// log p(y | X) + log priors (if used) of the GP as configured.
template <std::size_t Capacity, std::size_t Dim>
double map_objective_value(const GaussianProcess<Capacity, Dim>& gp,
                           const FitOptions& options) noexcept {
  double value = gp.log_marginal_likelihood();
  if (options.use_priors) {
    const KernelParameters<Dim>& k = gp.config().kernel;
    for (const double l : k.length_scales) value += log_density(options.length_scale_prior, l).value;
    value += log_density(options.signal_variance_prior, k.signal_variance).value;
  }
  return value;
}

namespace detail {

// Minimisation of F(theta) = -objective by projected BFGS on a box; P = Dim + 1 parameters.
template <std::size_t Capacity, std::size_t Dim>
class TickFit {
 public:
  static constexpr std::size_t P = Dim + 1;
  using Vec = std::array<double, P>;

  TickFit(GaussianProcess<Capacity, Dim>& gp, const FitOptions& options) noexcept
      : gp_(gp), options_(options), config_(gp.config()) {
    lower_.fill(std::log(options.min_length_scale));
    upper_.fill(std::log(options.max_length_scale));
    lower_[Dim] = std::log(options.min_signal_variance);
    upper_[Dim] = std::log(options.max_signal_variance);
  }

  TickFitResult run(std::size_t max_iterations) noexcept;

 private:
  static constexpr double kArmijo = 1e-4;
  static constexpr double kFirstStep = 0.1;           // first step length in log units (10 %)
  static constexpr double kMaxStep = 1.0;             // no step changes a hyperparameter by more than e
  static constexpr double kGradientTolerance = 1e-6;  // on the projected gradient, nats
  static constexpr double kStepTolerance = 1e-9;

  // Configures the GP at theta (valid: inside the bounds) and returns F there.
  double evaluate(const Vec& theta) noexcept {
    for (std::size_t d = 0; d < Dim; ++d) config_.kernel.length_scales[d] = std::exp(theta[d]);
    config_.kernel.signal_variance = std::exp(theta[Dim]);
    (void)gp_.configure(config_);  // ok or jittered; both usable
    ++result_.evaluations;
    return -map_objective_value(gp_, options_);
  }

  // grad F at theta, the GP being configured there.
  Vec gradient(const Vec& theta) const noexcept {
    const std::array<double, P> g = gp_.log_marginal_likelihood_gradient();
    Vec out;
    for (std::size_t i = 0; i < P; ++i) out[i] = -g[i];
    if (options_.use_priors) {
      for (std::size_t d = 0; d < Dim; ++d) {
        out[d] -= log_density(options_.length_scale_prior, std::exp(theta[d])).d_log;
      }
      out[Dim] -= log_density(options_.signal_variance_prior, std::exp(theta[Dim])).d_log;
    }
    return out;
  }

  // A coordinate at a bound whose descent direction leaves the box is held for the step.
  std::array<bool, P> held(const Vec& theta, const Vec& g) const noexcept {
    std::array<bool, P> h{};
    for (std::size_t i = 0; i < P; ++i) {
      h[i] = (theta[i] <= lower_[i] && g[i] > 0.0) || (theta[i] >= upper_[i] && g[i] < 0.0);
    }
    return h;
  }

  GaussianProcess<Capacity, Dim>& gp_;
  const FitOptions& options_;
  GpConfig<Dim> config_;
  Vec lower_{}, upper_{};
  std::array<Vec, P> inverse_hessian_{};  // BFGS's estimate, symmetric
  TickFitResult result_{};
};

template <std::size_t P>
double dot(const std::array<double, P>& u, const std::array<double, P>& v) noexcept {
  double s = 0.0;
  for (std::size_t i = 0; i < P; ++i) s += u[i] * v[i];
  return s;
}

template <std::size_t P>
double max_abs(const std::array<double, P>& v) noexcept {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

template <std::size_t Capacity, std::size_t Dim>
TickFitResult TickFit<Capacity, Dim>::run(std::size_t max_iterations) noexcept {
  // The start: the GP's own hyperparameters, clamped into the box. Inside it the GP is used as
  // it is (no refactor, and no exp(log(l)) rounding of the caller's values).
  Vec x{};
  for (std::size_t d = 0; d < Dim; ++d) x[d] = std::log(config_.kernel.length_scales[d]);
  x[Dim] = std::log(config_.kernel.signal_variance);
  bool inside = true;
  for (std::size_t i = 0; i < P; ++i) {
    const double c = std::clamp(x[i], lower_[i], upper_[i]);
    inside = inside && c == x[i];
    x[i] = c;
  }
  double f = inside ? -map_objective_value(gp_, options_) : evaluate(x);
  Vec g = gradient(x);
  bool gp_at_x = true;  // the GP is configured at x (not at a rejected trial)

  const double h0 = kFirstStep / std::max(max_abs(g), 1e-12);
  for (std::size_t i = 0; i < P; ++i) {
    inverse_hessian_[i].fill(0.0);
    inverse_hessian_[i][i] = h0;
  }

  for (std::size_t iteration = 0; iteration < max_iterations; ++iteration) {
    const std::array<bool, P> fixed = held(x, g);
    Vec projected = g;
    for (std::size_t i = 0; i < P; ++i) projected[i] = fixed[i] ? 0.0 : g[i];
    if (max_abs(projected) < kGradientTolerance) {
      result_.converged = true;
      break;
    }
    // p = -H_ff g_f on the free coordinates: a principal block of a positive definite H, so
    // a descent direction.
    Vec p{};
    for (std::size_t i = 0; i < P; ++i) {
      if (fixed[i]) continue;
      for (std::size_t j = 0; j < P; ++j) p[i] -= inverse_hessian_[i][j] * projected[j];
    }
    const double length = max_abs(p);
    if (length > kMaxStep) {
      for (double& v : p) v *= kMaxStep / length;
    }

    double t = 1.0;
    bool accepted = false;
    Vec x_new{};
    double f_new = 0.0;
    for (std::size_t halving = 0; halving <= kTickFitMaxHalvings; ++halving, t *= 0.5) {
      for (std::size_t i = 0; i < P; ++i) x_new[i] = std::clamp(x[i] + t * p[i], lower_[i], upper_[i]);
      Vec s{};
      for (std::size_t i = 0; i < P; ++i) s[i] = x_new[i] - x[i];
      if (max_abs(s) < kStepTolerance) break;
      f_new = evaluate(x_new);
      gp_at_x = false;
      if (f_new <= f + kArmijo * dot(g, s)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;

    const Vec g_new = gradient(x_new);
    Vec s{}, y{};
    for (std::size_t i = 0; i < P; ++i) {
      s[i] = x_new[i] - x[i];
      y[i] = g_new[i] - g[i];
    }
    const double sy = dot(s, y);
    if (sy > 1e-300) {
      if (result_.iterations == 0) {  // rescale the first guess by the curvature just seen
        const double gamma = sy / dot(y, y);
        for (std::size_t i = 0; i < P; ++i) {
          inverse_hessian_[i].fill(0.0);
          inverse_hessian_[i][i] = gamma;
        }
      }
      // H <- (I - rho s y^T) H (I - rho y s^T) + rho s s^T, rho = 1 / (y^T s).
      const double rho = 1.0 / sy;
      Vec hy{};
      for (std::size_t i = 0; i < P; ++i) hy[i] = dot(inverse_hessian_[i], y);
      const double c = rho * rho * dot(y, hy) + rho;
      for (std::size_t i = 0; i < P; ++i) {
        for (std::size_t j = 0; j < P; ++j) {
          inverse_hessian_[i][j] += c * s[i] * s[j] - rho * (hy[i] * s[j] + s[i] * hy[j]);
        }
      }
    }  // else: the curvature condition fails; H stays positive definite as it is
    x = x_new;
    f = f_new;
    g = g_new;
    gp_at_x = true;
    ++result_.iterations;
  }
  if (!gp_at_x) f = evaluate(x);  // a rejected trial was the last configured: back to x
  result_.objective = -f;
  return result_;
}

}  // namespace detail

// Status empty (no data) or invalid_argument (validate(options) fails) leaves the GP as it was.
template <std::size_t Capacity, std::size_t Dim>
TickFitResult tick_map_fit(GaussianProcess<Capacity, Dim>& gp, const FitOptions& options,
                           std::size_t max_iterations) noexcept {
  TickFitResult result;
  if (validate(options) != base::Status::ok) {
    result.status = base::Status::invalid_argument;
  } else if (gp.empty()) {
    result.status = base::Status::empty;
  } else {
    result = detail::TickFit<Capacity, Dim>(gp, options).run(max_iterations);
  }
  return result;
}

}  // namespace erm::gp
