// MAP fit of the GP's kernel hyperparameters (see gp_hyperparameters.hpp). Dense Eigen
// algebra: n is small and this runs outside the tick path.

#include "algorithms/gp/gp_hyperparameters.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <numbers>
#include <vector>

namespace erm::gp {

namespace {

template <std::size_t Dim>
bool finite_data(std::span<const std::array<double, Dim>> x, std::span<const double> y) {
  for (const auto& p : x) {
    for (const double v : p) {
      if (!std::isfinite(v)) return false;
    }
  }
  return std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); });
}

template <std::size_t Dim>
GpConfig<Dim> with_theta(GpConfig<Dim> config, const std::vector<double>& theta) {
  for (std::size_t d = 0; d < Dim; ++d) config.kernel.length_scales[d] = std::exp(theta[d]);
  config.kernel.signal_variance = std::exp(theta[Dim]);
  return config;
}

// What the NLopt callback needs, and the best point it has seen: NLopt may stop with an
// exception (e.g. roundoff-limited) after having evaluated a better point than it returns.
template <std::size_t Dim>
struct Problem {
  std::span<const std::array<double, Dim>> x;
  std::span<const double> y;
  GpConfig<Dim> base;
  const FitOptions* options;
  double best_value = -std::numeric_limits<double>::infinity();
  std::vector<double> best_theta;
};

template <std::size_t Dim>
double evaluate(const std::vector<double>& theta, std::vector<double>& gradient, void* data) {
  auto& problem = *static_cast<Problem<Dim>*>(data);
  const MapObjective<Dim> objective =
      map_objective<Dim>(problem.x, problem.y, with_theta(problem.base, theta), *problem.options);
  if (!gradient.empty()) {
    std::copy(objective.gradient.begin(), objective.gradient.end(), gradient.begin());
  }
  if (objective.value > problem.best_value) {
    problem.best_value = objective.value;
    problem.best_theta = theta;
  }
  // NLopt's L-BFGS cannot step on -inf; a very low finite value turns it back.
  return std::isfinite(objective.value) ? objective.value : -1e300;
}

}  // namespace

template <std::size_t Dim>
MapObjective<Dim> map_objective(std::span<const std::array<double, Dim>> x,
                                std::span<const double> y, const GpConfig<Dim>& config,
                                const FitOptions& options) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const KernelParameters<Dim>& p = config.kernel;
  const auto at = [](Eigen::Index i) { return static_cast<std::size_t>(i); };

  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) k(i, j) = k(j, i) = kernel(p, x[at(i)], x[at(j)]);
  }
  MapObjective<Dim> result;
  const Eigen::MatrixXd a = k + config.noise_variance * Eigen::MatrixXd::Identity(n, n);
  const Eigen::LLT<Eigen::MatrixXd> llt(a);
  if (llt.info() != Eigen::Success) {
    result.value = result.log_marginal_likelihood = -std::numeric_limits<double>::infinity();
    return result;
  }
  Eigen::VectorXd y_vector(n);
  for (Eigen::Index i = 0; i < n; ++i) y_vector(i) = y[at(i)];
  double mean = config.prior_mean;
  if (config.mean_kind == MeanKind::ml_constant) {
    // The ML constant at this theta, m = 1^T A^-1 y / 1^T A^-1 1 (see the header).
    const Eigen::VectorXd a_inv_ones = llt.solve(Eigen::VectorXd::Ones(n));
    mean = a_inv_ones.dot(y_vector) / a_inv_ones.sum();
  }
  result.mean = mean;
  const Eigen::VectorXd residual = y_vector.array() - mean;
  const Eigen::VectorXd alpha = llt.solve(residual);
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  result.log_marginal_likelihood = -0.5 * residual.dot(alpha) - 0.5 * log_det -
                                   0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);

  // d lml / d theta = 1/2 tr(W dK/dtheta), W = alpha alpha^T - A^-1 (symmetric), with
  //   dK/d log sf2 = K,  dK_ij/d log l_d = sf2 g(r2_ij) (x_id - x_jd)^2 / l_d^2.
  const Eigen::MatrixXd w = alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
  result.gradient[Dim] = 0.5 * (w.array() * k.array()).sum();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) {  // the diagonal's dK is zero; W is symmetric
      const std::array<double, Dim>& xi = x[at(i)];
      const std::array<double, Dim>& xj = x[at(j)];
      const double g =
          p.signal_variance * radial_factor(p.kind, scaled_squared_distance(p, xi, xj));
      for (std::size_t d = 0; d < Dim; ++d) {
        const double u = (xi[d] - xj[d]) / p.length_scales[d];
        result.gradient[d] += w(i, j) * g * u * u;
      }
    }
  }

  result.value = result.log_marginal_likelihood;
  if (options.use_priors) {
    for (std::size_t d = 0; d < Dim; ++d) {
      const GammaLogDensity prior = log_density(options.length_scale_prior, p.length_scales[d]);
      result.value += prior.value;
      result.gradient[d] += prior.d_log;
    }
    const GammaLogDensity prior = log_density(options.signal_variance_prior, p.signal_variance);
    result.value += prior.value;
    result.gradient[Dim] += prior.d_log;
  }
  return result;
}

template <std::size_t Dim>
FitResult<Dim> fit_hyperparameters(std::span<const std::array<double, Dim>> x,
                                   std::span<const double> y, const GpConfig<Dim>& initial,
                                   const FitOptions& options) {
  FitResult<Dim> result;
  result.config = initial;
  if (x.size() != y.size()) {
    result.status = base::Status::size_mismatch;
  } else if (x.empty()) {
    result.status = base::Status::empty;
  } else if (!finite_data(x, y)) {
    result.status = base::Status::not_finite;
  } else if (validate(initial) != base::Status::ok || validate(options) != base::Status::ok) {
    result.status = base::Status::invalid_argument;
  }
  if (result.status != base::Status::ok) return result;

  std::vector<double> lower(Dim + 1, std::log(options.min_length_scale));
  std::vector<double> upper(Dim + 1, std::log(options.max_length_scale));
  lower[Dim] = std::log(options.min_signal_variance);
  upper[Dim] = std::log(options.max_signal_variance);
  const auto clamped = [&](std::vector<double> theta) {
    for (std::size_t i = 0; i <= Dim; ++i) theta[i] = std::clamp(theta[i], lower[i], upper[i]);
    return theta;
  };

  // Starts: the initial configuration, then short, medium and long isotropic length-scales
  // with sf2 at the sample variance of y (the scale the data suggests).
  double mean_y = 0.0;
  for (const double v : y) mean_y += v / static_cast<double>(y.size());
  double variance_y = 0.0;
  for (const double v : y)
    variance_y += (v - mean_y) * (v - mean_y) / static_cast<double>(y.size());
  std::vector<std::vector<double>> starts;
  std::vector<double> theta(Dim + 1);
  for (std::size_t d = 0; d < Dim; ++d) theta[d] = std::log(initial.kernel.length_scales[d]);
  theta[Dim] = std::log(initial.kernel.signal_variance);
  starts.push_back(clamped(theta));
  for (const double l : {0.1, 0.3, 1.0}) {
    std::fill(theta.begin(), theta.begin() + Dim, std::log(l));
    theta[Dim] = std::log(std::max(variance_y, options.min_signal_variance));
    starts.push_back(clamped(theta));
  }

  Problem<Dim> problem{
      x, y, initial, &options, -std::numeric_limits<double>::infinity(), starts.front()};
  for (const std::vector<double>& start : starts) {
    nlopt::opt optimiser(nlopt::LD_LBFGS, static_cast<unsigned>(Dim + 1));
    optimiser.set_lower_bounds(lower);
    optimiser.set_upper_bounds(upper);
    optimiser.set_max_objective(&evaluate<Dim>, &problem);
    optimiser.set_ftol_rel(1e-12);
    optimiser.set_xtol_rel(1e-8);
    optimiser.set_maxeval(options.max_evaluations_per_start);
    std::vector<double> end = start;
    double value = 0.0;
    try {
      optimiser.optimize(end, value);
    } catch (const std::exception&) {
      // Roundoff-limited and similar stops still leave evaluated points: problem.best_* has them.
    }
  }
  result.config = with_theta(initial, problem.best_theta);
  result.objective = map_objective<Dim>(x, y, result.config, options);
  return result;
}

template MapObjective<2> map_objective<2>(std::span<const std::array<double, 2>>,
                                          std::span<const double>, const GpConfig<2>&,
                                          const FitOptions&);
template FitResult<2> fit_hyperparameters<2>(std::span<const std::array<double, 2>>,
                                             std::span<const double>, const GpConfig<2>&,
                                             const FitOptions&);

}  // namespace erm::gp
