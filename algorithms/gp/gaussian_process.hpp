#pragma once
// Gaussian-process regression for the tick path (METHOD.md section 5): the responder adds one
// observation per 50 ms tick, re-targets every point each step (the age penalty changes all
// targets), and asks for the posterior and its gradient while maximising the acquisition.
//
// Fixed capacity and input dimension; all storage inline (the Cholesky factor included); no
// heap, no exceptions, every loop bounded by Capacity or by a caller's span.
//
// Model: y_i = f(x_i) + e_i, f ~ GP(m, k), e_i ~ N(0, sn2 + delta_i). The factor is
// L L^T = A = K + diag(sn2 + delta), grown by one row per point (O(n^2)). The constant mean m
// is either fixed (config().prior_mean) or, with MeanKind::ml_constant, BoTorch's ConstantMean
// at its maximum-likelihood value given the kernel: m = 1^T A^-1 y / 1^T A^-1 1 = (w . L^-1 y) /
// (w . w), w = L^-1 1 (kept with the factor, one entry per new row), and 0 with no data. It is
// a fitted hyperparameter, not integrated out, so the predictive variance does not see it.
// The GP keeps both the whitened residuals z = L^-1 (y - m) and the weights alpha = L^-T z
// (two triangular solves per re-targeting, three with the ML mean; O(n^2)):
//   - predict / predict_batch use mu = m + (L^-1 k)^T z, whose rounding grows with
//     sqrt(cond(K + S)) rather than cond(K + S); they need L^-1 k for the variance anyway;
//   - predict_mean / predict_mean_batch use mu = m + k^T alpha, O(n) per input, for when only
//     the mean is wanted (the responder from beta = 0 on). The two agree to rounding; only on
//     near-singular data (jittered duplicates) is the O(n) form the less accurate one.
//
// Pivot policy: when a new point's squared pivot (its Schur complement
// k(x,x) + sn2 - l^T l) falls below min_pivot() = 1e-10 (sf2 + sn2) -- a duplicate or
// near-duplicate input with tiny noise, or rounding -- it is raised to that floor. This is
// exactly the factor of a model whose noise variance for that point is sn2 + delta_i, with
// delta_i = floor - pivot^2 recorded as jitter(i). The point is added and add_point returns
// Status::jittered. The squared pivot is never below sn2 in exact arithmetic (rounding moves it
// by ~eps sf2), so with the default noise (sn2 = 0.01) jitter only appears with a tiny
// configured noise, e.g. sn2 < 1e-10 sf2 and a duplicated input.
//
// The implementation is in gaussian_process.ipp; GaussianProcess<30, 2> is compiled once in
// gaussian_process.cpp. Another instantiation needs that .ipp included in one source file.

#include <array>
#include <cstddef>
#include <span>

#include "algorithms/gp/gp_config.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

// Posterior of the LATENT function f at one input: observation noise is not included.
template <std::size_t Dim>
struct LatentPrediction {
  double mean = 0.0;                            // mu(x)
  double variance = 0.0;                        // sigma^2(x), clamped at >= 0
  std::array<double, Dim> mean_gradient{};      // grad_x mu(x)
  std::array<double, Dim> variance_gradient{};  // grad_x sigma^2(x); zero where it was clamped
};

// Latent posterior mean alone, with its gradient.
template <std::size_t Dim>
struct LatentMean {
  double mean = 0.0;                   // mu(x)
  std::array<double, Dim> gradient{};  // grad_x mu(x)
};

// The latent mean with its Hessian, for Newton steps on it.
template <std::size_t Dim>
struct LatentMeanCurvature {
  double mean = 0.0;
  std::array<double, Dim> gradient{};
  std::array<std::array<double, Dim>, Dim> hessian{};  // symmetric
};

template <std::size_t Capacity = 30, std::size_t Dim = 2>
class GaussianProcess {
 public:
  using Point = std::array<double, Dim>;
  using Config = GpConfig<Dim>;
  using Prediction = LatentPrediction<Dim>;
  using Mean = LatentMean<Dim>;
  using MeanCurvature = LatentMeanCurvature<Dim>;

  static constexpr std::size_t capacity = Capacity;
  static constexpr std::size_t dimension = Dim;
  // predict_batch works through its input in chunks of this many candidates; the chunk's
  // kernel rows (Capacity x batch_chunk doubles) are the GP's inline scratch.
  static constexpr std::size_t batch_chunk = 64;

  // Default configuration (GpConfig's defaults), no data.
  GaussianProcess() noexcept;

  // Validates (invalid_argument leaves everything unchanged), then refactors the points
  // already held under the new hyperparameters: O(n^3 / 6). jittered if a pivot was raised.
  base::Status configure(const Config& config) noexcept;
  const Config& config() const noexcept { return config_; }

  // Appends one observation: O(n^2). capacity_exceeded when full, not_finite for a NaN or
  // infinite x or y; in both cases nothing changes. jittered: added, with jitter(size() - 1) > 0.
  base::Status add_point(const Point& x, double y) noexcept;

  // Replaces every target (y.size() == size(), else size_mismatch) and re-solves, O(n^2);
  // the factor does not depend on targets and is kept. not_finite leaves all unchanged.
  base::Status set_targets(std::span<const double> y) noexcept;
  // One target (i < size(), else invalid_argument); the same O(n^2) re-solve.
  base::Status set_target(std::size_t i, double y) noexcept;

  // Drops every point; the configuration stays (and the constant mean returns to its no-data
  // value: prior_mean, or 0 for the ML constant).
  void clear() noexcept;

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == Capacity; }

  // Observation i, i < size().
  Point point(std::size_t i) const noexcept;
  double target(std::size_t i) const noexcept { return targets_[i]; }
  // Extra noise variance delta_i the pivot policy gave point i (0 for most points).
  double jitter(std::size_t i) const noexcept { return jitter_[i]; }
  // The floor on a squared pivot: 1e-10 (sf2 + sn2).
  double min_pivot() const noexcept { return min_pivot_; }

  // Latent posterior mean, variance and both gradients at x: O(n^2). not_finite for a
  // non-finite x. With no data: the prior (m, sf2, zero gradients).
  base::Result<Prediction> predict(const Point& x) const noexcept;

  // Latent posterior mean and variance at many inputs (a candidate scan), without gradients.
  // Spans of equal length (else size_mismatch); not_finite if any input is, with nothing written.
  // Uses the GP's inline scratch, hence non-const: one caller at a time.
  base::Status predict_batch(std::span<const Point> x, std::span<double> mean,
                             std::span<double> variance) noexcept;

  // Latent posterior mean and its gradient at x: O(n). not_finite for a non-finite x.
  base::Result<Mean> predict_mean(const Point& x) const noexcept;

  // Latent posterior mean, gradient and Hessian at x: O(n). invalid_argument for Matern 3/2,
  // which is not twice differentiable at the data; not_finite for a non-finite x.
  base::Result<MeanCurvature> predict_mean_curvature(const Point& x) const noexcept;

  // Latent posterior mean at many inputs, O(n) each; equal spans (else size_mismatch),
  // not_finite with nothing written. Needs no scratch beyond the stack.
  base::Status predict_mean_batch(std::span<const Point> x, std::span<double> mean) const noexcept;

  // log p(y | X) of the held data under the current model (jitter included), at the constant
  // mean in use (with the ML constant: the likelihood profiled over m): O(n).
  double log_marginal_likelihood() const noexcept;

  // Gradient of log_marginal_likelihood() w.r.t. theta = (log l_1, ..., log l_Dim, log sf2):
  // 1/2 tr((alpha alpha^T - A^-1) dK/dtheta) (Rasmussen & Williams eq. 5.9), dK/d log sf2 = K,
  // dK_ij/d log l_d = sf2 g(r2_ij) (x_id - x_jd)^2 / l_d^2; the noise and the jitter are not
  // parameters. With the ML constant it is the gradient of the profiled likelihood: d/dm is
  // zero at m, so m's own change drops out. O(n^3), A^-1 a column at a time from the factor;
  // zero with no data. For the tick-path MAP fit (gp_tick_fit.hpp).
  std::array<double, Dim + 1> log_marginal_likelihood_gradient() const noexcept;

  // The constant mean m every prediction uses: prior_mean (fixed), or the ML constant for the
  // current points and targets (0 with none). Recomputed whenever either changes.
  double constant_mean() const noexcept { return mean_; }

  // alpha = (K + diag(sn2 + delta))^-1 (y - m), one weight per point: mu(x) = m + sum_j alpha_j
  // k(x, x_j), m = constant_mean(). For callers that cache kernel values at fixed inputs (the
  // acquisition scan).
  std::span<const double> weights() const noexcept { return {weights_.data(), size_}; }

 private:
  double* factor_row(std::size_t i) noexcept { return &factor_[i * Capacity]; }
  const double* factor_row(std::size_t i) const noexcept { return &factor_[i * Capacity]; }

  void scaled_squared_distances(const Point& x, std::size_t n, double* r2) const noexcept;
  template <KernelKind Kind>
  void kernel_row(const Point& x, std::size_t n, double* row) const noexcept;
  void forward_substitute(std::size_t n, double* v) const noexcept;
  void backward_substitute(std::size_t n, double* v) const noexcept;
  base::Status append_factor_row(std::size_t i) noexcept;
  base::Status refactor() noexcept;
  void solve_targets() noexcept;
  double ml_constant_mean() noexcept;
  template <KernelKind Kind>
  Prediction predict_with(const Point& x) const noexcept;
  template <KernelKind Kind>
  Mean predict_mean_with(const Point& x) const noexcept;
  template <KernelKind Kind>
  MeanCurvature predict_mean_curvature_with(const Point& x) const noexcept;
  template <KernelKind Kind>
  void predict_mean_chunk(std::span<const Point> x, double* mean) const noexcept;
  template <KernelKind Kind>
  void predict_chunk(std::span<const Point> x, double* mean, double* variance) noexcept;
  template <KernelKind Kind>
  std::array<double, Dim + 1> log_marginal_likelihood_gradient_with() const noexcept;

  Config config_{};
  std::array<double, Dim> inverse_squared_length_scales_{};
  double min_pivot_ = 0.0;

  std::size_t size_ = 0;
  std::array<std::array<double, Capacity>, Dim> inputs_{};  // inputs_[d][j]: loops run over j
  std::array<double, Capacity> targets_{};
  std::array<double, Capacity> jitter_{};
  std::array<double, Capacity * Capacity> factor_{};   // L, row-major, lower triangle used
  std::array<double, Capacity> inverse_pivots_{};      // 1 / L_ii
  std::array<double, Capacity> whitened_ones_{};       // w = L^-1 1, row i with row i of L
  std::array<double, Capacity> whitened_residuals_{};  // z = L^-1 (y - m)
  std::array<double, Capacity> weights_{};             // alpha = L^-T z
  double mean_ = 0.0;                                  // m, see constant_mean()

  std::array<std::array<double, batch_chunk>, Dim> batch_inputs_{};  // [d][candidate]
  std::array<double, Capacity * batch_chunk> batch_rows_{};          // [point][candidate]
};

extern template class GaussianProcess<30, 2>;

}  // namespace erm::gp
