#pragma once
// Definitions of GaussianProcess; see gaussian_process.hpp for the model and the pivot policy.
// Include only where a GaussianProcess instantiation is compiled.
//
// Loops that run over points or candidates read contiguous arrays (inputs_[d][j], factor
// rows, batch_rows_[j][c]) and use the kernel chosen at compile time, so GCC can vectorise
// them; the kernel kind is dispatched once per call (per chunk in a batch).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "algorithms/gp/gaussian_process.hpp"

namespace erm::gp {

namespace detail {

template <std::size_t Dim>
bool all_finite(const std::array<double, Dim>& x) noexcept {
  bool finite = true;
  for (const double v : x) finite = finite && std::isfinite(v);
  return finite;
}

// Relative floor on a squared pivot; see the pivot policy in gaussian_process.hpp.
inline constexpr double relative_min_pivot = 1e-10;

}  // namespace detail

template <std::size_t Capacity, std::size_t Dim>
GaussianProcess<Capacity, Dim>::GaussianProcess() noexcept {
  configure(Config{});  // the defaults are valid and there is nothing to refactor
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::configure(const Config& config) noexcept {
  if (validate(config) != base::Status::ok) return base::Status::invalid_argument;
  config_ = config;
  for (std::size_t d = 0; d < Dim; ++d) {
    const double l = config.kernel.length_scales[d];
    inverse_squared_length_scales_[d] = 1.0 / (l * l);
  }
  min_pivot_ = detail::relative_min_pivot * (config.kernel.signal_variance + config.noise_variance);
  return refactor();
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::add_point(const Point& x, double y) noexcept {
  if (full()) return base::Status::capacity_exceeded;
  if (!detail::all_finite(x) || !std::isfinite(y)) return base::Status::not_finite;
  // Slot size_ is not part of the state until size_ grows, so writing it is invisible on failure.
  for (std::size_t d = 0; d < Dim; ++d) inputs_[d][size_] = x[d];
  targets_[size_] = y;
  const base::Status status = append_factor_row(size_);
  ++size_;
  solve_targets();
  return status;
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::set_targets(std::span<const double> y) noexcept {
  if (y.size() != size_) return base::Status::size_mismatch;
  if (!std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); })) {
    return base::Status::not_finite;
  }
  std::copy(y.begin(), y.end(), targets_.begin());
  solve_targets();
  return base::Status::ok;
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::set_target(std::size_t i, double y) noexcept {
  if (i >= size_) return base::Status::invalid_argument;
  if (!std::isfinite(y)) return base::Status::not_finite;
  targets_[i] = y;
  solve_targets();
  return base::Status::ok;
}

template <std::size_t Capacity, std::size_t Dim>
void GaussianProcess<Capacity, Dim>::clear() noexcept {
  size_ = 0;
  solve_targets();  // nothing to solve; sets the no-data mean
}

template <std::size_t Capacity, std::size_t Dim>
typename GaussianProcess<Capacity, Dim>::Point GaussianProcess<Capacity, Dim>::point(
    std::size_t i) const noexcept {
  Point x{};
  for (std::size_t d = 0; d < Dim; ++d) x[d] = inputs_[d][i];
  return x;
}

template <std::size_t Capacity, std::size_t Dim>
base::Result<typename GaussianProcess<Capacity, Dim>::Prediction>
GaussianProcess<Capacity, Dim>::predict(const Point& x) const noexcept {
  if (!detail::all_finite(x)) return base::Status::not_finite;
  return visit_kernel(config_.kernel.kind,
                      [&](auto kind) { return predict_with<decltype(kind)::value>(x); });
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::predict_batch(std::span<const Point> x,
                                                           std::span<double> mean,
                                                           std::span<double> variance) noexcept {
  if (mean.size() != x.size() || variance.size() != x.size()) return base::Status::size_mismatch;
  if (!std::all_of(x.begin(), x.end(), [](const Point& p) { return detail::all_finite(p); })) {
    return base::Status::not_finite;
  }
  for (std::size_t begin = 0; begin < x.size(); begin += batch_chunk) {
    const std::size_t count = std::min(batch_chunk, x.size() - begin);
    visit_kernel(config_.kernel.kind, [&](auto kind) {
      predict_chunk<decltype(kind)::value>(x.subspan(begin, count), &mean[begin], &variance[begin]);
    });
  }
  return base::Status::ok;
}

template <std::size_t Capacity, std::size_t Dim>
base::Result<typename GaussianProcess<Capacity, Dim>::Mean>
GaussianProcess<Capacity, Dim>::predict_mean(const Point& x) const noexcept {
  if (!detail::all_finite(x)) return base::Status::not_finite;
  return visit_kernel(
      config_.kernel.kind, [&](auto kind) { return predict_mean_with<decltype(kind)::value>(x); });
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::predict_mean_batch(
    std::span<const Point> x, std::span<double> mean) const noexcept {
  if (mean.size() != x.size()) return base::Status::size_mismatch;
  if (!std::all_of(x.begin(), x.end(), [](const Point& p) { return detail::all_finite(p); })) {
    return base::Status::not_finite;
  }
  for (std::size_t begin = 0; begin < x.size(); begin += batch_chunk) {
    const std::size_t count = std::min(batch_chunk, x.size() - begin);
    visit_kernel(config_.kernel.kind, [&](auto kind) {
      predict_mean_chunk<decltype(kind)::value>(x.subspan(begin, count), &mean[begin]);
    });
  }
  return base::Status::ok;
}

template <std::size_t Capacity, std::size_t Dim>
double GaussianProcess<Capacity, Dim>::log_marginal_likelihood() const noexcept {
  // -1/2 z^T z - 1/2 log det(L L^T) - n/2 log(2 pi), with log det = 2 sum log L_ii.
  double fit = 0.0;  // (y - m)^T (L L^T)^-1 (y - m) = z^T z
  double log_det_half = 0.0;
  for (std::size_t i = 0; i < size_; ++i) {
    fit += whitened_residuals_[i] * whitened_residuals_[i];
    log_det_half -= std::log(inverse_pivots_[i]);
  }
  const double n = static_cast<double>(size_);
  return -0.5 * fit - log_det_half - 0.5 * n * std::log(2.0 * std::numbers::pi);
}

template <std::size_t Capacity, std::size_t Dim>
std::array<double, Dim + 1> GaussianProcess<Capacity, Dim>::log_marginal_likelihood_gradient()
    const noexcept {
  return visit_kernel(config_.kernel.kind, [&](auto kind) {
    return log_marginal_likelihood_gradient_with<decltype(kind)::value>();
  });
}

// With W = alpha alpha^T - A^-1 (symmetric), the gradient is 1/2 sum_ij W_ij dK_ij: the
// diagonal (dK_jj = sf2 for log sf2, 0 for a length-scale) once, each pair i > j twice. So
// column j of A^-1 = L^-T L^-1 e_j is needed only at i >= j: L^-1 e_j is zero above j, and back
// substitution reaches entry i from the entries below it alone, so both solves run over
// i = j..n-1 only (n^3 / 3 multiply-adds in all, a third of two full solves per column).
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
std::array<double, Dim + 1> GaussianProcess<Capacity, Dim>::log_marginal_likelihood_gradient_with()
    const noexcept {
  const std::size_t n = size_;
  const double sf2 = config_.kernel.signal_variance;
  std::array<double, Dim + 1> gradient{};
  std::array<double, Capacity> column;  // column j of A^-1, entries j..n-1
  std::array<double, Capacity> r2;      // scaled squared distances from x_j
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = j; i < n; ++i) {  // L^-1 e_j
      const double* l = factor_row(i);
      double s = i == j ? 1.0 : 0.0;
      for (std::size_t k = j; k < i; ++k) s -= l[k] * column[k];
      column[i] = s * inverse_pivots_[i];
    }
    for (std::size_t i = n; i-- > j;) {  // L^-T of that, reading column i of L
      double s = column[i];
      for (std::size_t k = i + 1; k < n; ++k) s -= factor_row(k)[i] * column[k];
      column[i] = s * inverse_pivots_[i];
    }
    gradient[Dim] += 0.5 * (weights_[j] * weights_[j] - column[j]) * sf2;
    scaled_squared_distances(point(j), n, r2.data());
    for (std::size_t i = j + 1; i < n; ++i) {
      const RadialTerms t = radial_terms<Kind>(r2[i]);
      const double w = weights_[i] * weights_[j] - column[i];
      gradient[Dim] += w * sf2 * t.correlation;
      const double wg = w * sf2 * t.radial_factor;
      for (std::size_t d = 0; d < Dim; ++d) {
        const double u = inputs_[d][i] - inputs_[d][j];
        gradient[d] += wg * u * u * inverse_squared_length_scales_[d];
      }
    }
  }
  return gradient;
}

// r2[j] = sum_d (x_d - x_jd)^2 / l_d^2 for the first n points.
template <std::size_t Capacity, std::size_t Dim>
void GaussianProcess<Capacity, Dim>::scaled_squared_distances(const Point& x, std::size_t n,
                                                              double* r2) const noexcept {
  std::fill(r2, r2 + n, 0.0);
  for (std::size_t d = 0; d < Dim; ++d) {
    const double xd = x[d];
    const double w = inverse_squared_length_scales_[d];
    const double* xs = inputs_[d].data();
    for (std::size_t j = 0; j < n; ++j) {
      const double u = xd - xs[j];
      r2[j] += u * u * w;
    }
  }
}

// row[j] = k(x, x_j) for the first n points.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
void GaussianProcess<Capacity, Dim>::kernel_row(const Point& x, std::size_t n,
                                                double* row) const noexcept {
  scaled_squared_distances(x, n, row);
  const double sf2 = config_.kernel.signal_variance;
  for (std::size_t j = 0; j < n; ++j) row[j] = sf2 * correlation<Kind>(row[j]);
}

// v <- L^-1 v over the first n entries (rows of L are contiguous: one dot product per row).
template <std::size_t Capacity, std::size_t Dim>
void GaussianProcess<Capacity, Dim>::forward_substitute(std::size_t n, double* v) const noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    const double* l = factor_row(i);
    double s = v[i];
    for (std::size_t j = 0; j < i; ++j) s -= l[j] * v[j];
    v[i] = s * inverse_pivots_[i];
  }
}

// v <- L^-T v over the first n entries, column-oriented so that it too reads rows of L.
template <std::size_t Capacity, std::size_t Dim>
void GaussianProcess<Capacity, Dim>::backward_substitute(std::size_t n, double* v) const noexcept {
  for (std::size_t i = n; i-- > 0;) {
    const double* l = factor_row(i);
    const double vi = v[i] * inverse_pivots_[i];
    v[i] = vi;
    for (std::size_t j = 0; j < i; ++j) v[j] -= l[j] * vi;
  }
}

// Row i of L from point i against points 0..i-1 (whose rows are in place), with the pivot policy.
template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::append_factor_row(std::size_t i) noexcept {
  double* l = factor_row(i);
  const Point x = point(i);
  visit_kernel(config_.kernel.kind,
               [&](auto kind) { kernel_row<decltype(kind)::value>(x, i, l); });
  forward_substitute(i, l);
  double squared_pivot = config_.kernel.signal_variance + config_.noise_variance;
  for (std::size_t j = 0; j < i; ++j) squared_pivot -= l[j] * l[j];

  base::Status status = base::Status::ok;
  jitter_[i] = 0.0;
  if (!(squared_pivot >= min_pivot_)) {
    jitter_[i] = min_pivot_ - squared_pivot;
    squared_pivot = min_pivot_;
    status = base::Status::jittered;
  }
  const double pivot = std::sqrt(squared_pivot);
  l[i] = pivot;
  inverse_pivots_[i] = 1.0 / pivot;
  // Row i of w = L^-1 1: one step of forward substitution, rows 0..i-1 of w being in place.
  double w = 1.0;
  for (std::size_t j = 0; j < i; ++j) w -= l[j] * whitened_ones_[j];
  whitened_ones_[i] = w * inverse_pivots_[i];
  return status;
}

template <std::size_t Capacity, std::size_t Dim>
base::Status GaussianProcess<Capacity, Dim>::refactor() noexcept {
  base::Status status = base::Status::ok;
  for (std::size_t i = 0; i < size_; ++i) {
    if (append_factor_row(i) == base::Status::jittered) status = base::Status::jittered;
  }
  solve_targets();
  return status;
}

// m, then z = L^-1 (y - m), alpha = L^-T z. The residuals are formed before the substitution
// in both modes (rather than z = L^-1 y - m w for the ML constant): rounding then scales with
// |y - m|, not |y|, and the fixed mode is what it always was.
template <std::size_t Capacity, std::size_t Dim>
void GaussianProcess<Capacity, Dim>::solve_targets() noexcept {
  mean_ = config_.mean_kind == MeanKind::ml_constant ? ml_constant_mean() : config_.prior_mean;
  for (std::size_t i = 0; i < size_; ++i) whitened_residuals_[i] = targets_[i] - mean_;
  forward_substitute(size_, whitened_residuals_.data());
  weights_ = whitened_residuals_;
  backward_substitute(size_, weights_.data());
}

// m = 1^T A^-1 y / 1^T A^-1 1 = (w . L^-1 y) / (w . w), 0 with no data. w . w > 0 for n >= 1
// (A is positive definite). Uses whitened_residuals_ as scratch for L^-1 y.
template <std::size_t Capacity, std::size_t Dim>
double GaussianProcess<Capacity, Dim>::ml_constant_mean() noexcept {
  if (size_ == 0) return 0.0;
  double* z0 = whitened_residuals_.data();
  std::copy(targets_.begin(), targets_.begin() + static_cast<std::ptrdiff_t>(size_), z0);
  forward_substitute(size_, z0);
  double wy = 0.0;
  double ww = 0.0;
  for (std::size_t i = 0; i < size_; ++i) {
    wy += whitened_ones_[i] * z0[i];
    ww += whitened_ones_[i] * whitened_ones_[i];
  }
  return wy / ww;
}

// With v = L^-1 k and G_d = L^-1 dk/dx_d (dk_j/dx_d = -sf2 g(r2_j) (x_d - x_jd) / l_d^2):
//   mu = m + v^T z,  s2 = sf2 - v^T v,  dmu/dx_d = G_d^T z,  ds2/dx_d = -2 G_d^T v.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
typename GaussianProcess<Capacity, Dim>::Prediction GaussianProcess<Capacity, Dim>::predict_with(
    const Point& x) const noexcept {
  const std::size_t n = size_;
  const double sf2 = config_.kernel.signal_variance;
  std::array<double, Capacity> radial;  // r2_j, then sf2 g(r2_j)
  std::array<double, Capacity> v;       // k, then L^-1 k
  std::array<double, Capacity> g;       // dk/dx_d, then G_d

  scaled_squared_distances(x, n, radial.data());
  for (std::size_t j = 0; j < n; ++j) {
    const RadialTerms terms = radial_terms<Kind>(radial[j]);
    v[j] = sf2 * terms.correlation;
    radial[j] = sf2 * terms.radial_factor;
  }
  forward_substitute(n, v.data());

  Prediction p;
  double explained = 0.0;
  double mean_sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    explained += v[j] * v[j];
    mean_sum += v[j] * whitened_residuals_[j];
  }
  p.mean = mean_ + mean_sum;
  p.variance = sf2 - explained;

  for (std::size_t d = 0; d < Dim; ++d) {
    const double xd = x[d];
    const double s = inverse_squared_length_scales_[d];
    const double* xs = inputs_[d].data();
    for (std::size_t j = 0; j < n; ++j) g[j] = -radial[j] * (xd - xs[j]) * s;
    forward_substitute(n, g.data());
    double mean_gradient = 0.0;
    double variance_gradient = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      mean_gradient += g[j] * whitened_residuals_[j];
      variance_gradient += g[j] * v[j];
    }
    p.mean_gradient[d] = mean_gradient;
    p.variance_gradient[d] = -2.0 * variance_gradient;
  }

  if (p.variance < 0.0) {  // rounding only; the clamped function is flat there
    p.variance = 0.0;
    p.variance_gradient.fill(0.0);
  }
  return p;
}

// mu = m + sum_j alpha_j k_j,  dmu/dx_d = -sum_j alpha_j sf2 g(r2_j) (x_d - x_jd) / l_d^2.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
typename GaussianProcess<Capacity, Dim>::Mean GaussianProcess<Capacity, Dim>::predict_mean_with(
    const Point& x) const noexcept {
  const std::size_t n = size_;
  const double sf2 = config_.kernel.signal_variance;
  std::array<double, Capacity> weighted_radial;  // r2_j, then alpha_j sf2 g(r2_j)
  scaled_squared_distances(x, n, weighted_radial.data());
  Mean m;
  double mean_sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const RadialTerms terms = radial_terms<Kind>(weighted_radial[j]);
    mean_sum += weights_[j] * sf2 * terms.correlation;
    weighted_radial[j] = weights_[j] * sf2 * terms.radial_factor;
  }
  m.mean = mean_ + mean_sum;
  for (std::size_t d = 0; d < Dim; ++d) {
    const double xd = x[d];
    const double* xs = inputs_[d].data();
    double sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) sum += weighted_radial[j] * (xd - xs[j]);
    m.gradient[d] = -sum * inverse_squared_length_scales_[d];
  }
  return m;
}

template <std::size_t Capacity, std::size_t Dim>
base::Result<typename GaussianProcess<Capacity, Dim>::MeanCurvature>
GaussianProcess<Capacity, Dim>::predict_mean_curvature(const Point& x) const noexcept {
  if (!detail::all_finite(x)) return base::Status::not_finite;
  switch (config_.kernel.kind) {
    case KernelKind::squared_exponential:
      return predict_mean_curvature_with<KernelKind::squared_exponential>(x);
    case KernelKind::matern52: return predict_mean_curvature_with<KernelKind::matern52>(x);
    case KernelKind::matern32: break;
  }
  return base::Status::invalid_argument;
}

// mu = m + sum_j a_j rho_j, grad mu = -sum_j a_j g_j v_j, Hess mu = -sum_j a_j (g_j Lambda +
// 2 g'_j v_j v_j^T), with a_j = alpha_j sf2 and v_j = Lambda (x - x_j). The kernel terms are
// computed in one pass over the points (it vectorises), the sums in short passes after it.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
typename GaussianProcess<Capacity, Dim>::MeanCurvature
GaussianProcess<Capacity, Dim>::predict_mean_curvature_with(const Point& x) const noexcept {
  const std::size_t n = size_;
  const double sf2 = config_.kernel.signal_variance;
  std::array<double, Capacity> value, slope, bend;  // a_j rho_j, a_j g_j, 2 a_j g'_j
  scaled_squared_distances(x, n, value.data());
  for (std::size_t j = 0; j < n; ++j) {
    const CurvatureTerms t = curvature_terms<Kind>(value[j]);
    const double a = weights_[j] * sf2;
    value[j] = a * t.correlation;
    slope[j] = a * t.radial_factor;
    bend[j] = 2.0 * a * t.radial_factor_slope;
  }
  // One pass for every sum: the accumulators are independent chains the CPU overlaps, where
  // a loop per sum would wait on each addition in turn.
  MeanCurvature m;
  m.mean = mean_;
  double slope_sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    std::array<double, Dim> v;
    for (std::size_t d = 0; d < Dim; ++d) v[d] = (x[d] - inputs_[d][j]) * inverse_squared_length_scales_[d];
    m.mean += value[j];
    slope_sum += slope[j];
    for (std::size_t d = 0; d < Dim; ++d) {
      m.gradient[d] -= slope[j] * v[d];
      for (std::size_t e = d; e < Dim; ++e) m.hessian[d][e] -= bend[j] * v[d] * v[e];
    }
  }
  for (std::size_t d = 0; d < Dim; ++d) {
    m.hessian[d][d] -= slope_sum * inverse_squared_length_scales_[d];
    for (std::size_t e = 0; e < d; ++e) m.hessian[d][e] = m.hessian[e][d];  // exactly symmetric
  }
  return m;
}

// Mean only, for at most batch_chunk candidates: per point j, one contiguous pass over them.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
void GaussianProcess<Capacity, Dim>::predict_mean_chunk(std::span<const Point> x,
                                                        double* mean) const noexcept {
  const std::size_t count = x.size();
  const double sf2 = config_.kernel.signal_variance;
  std::array<std::array<double, batch_chunk>, Dim> xs;
  for (std::size_t c = 0; c < count; ++c) {
    for (std::size_t d = 0; d < Dim; ++d) xs[d][c] = x[c][d];
  }
  std::array<double, batch_chunk> mean_sum{};
  std::array<double, batch_chunk> r2;
  for (std::size_t j = 0; j < size_; ++j) {
    std::fill(r2.begin(), r2.begin() + static_cast<std::ptrdiff_t>(count), 0.0);
    for (std::size_t d = 0; d < Dim; ++d) {
      const double xj = inputs_[d][j];
      const double s = inverse_squared_length_scales_[d];
      for (std::size_t c = 0; c < count; ++c) {
        const double u = xs[d][c] - xj;
        r2[c] += u * u * s;
      }
    }
    const double w = weights_[j] * sf2;
    for (std::size_t c = 0; c < count; ++c) mean_sum[c] += w * correlation<Kind>(r2[c]);
  }
  for (std::size_t c = 0; c < count; ++c) mean[c] = mean_ + mean_sum[c];
}

// One chunk of at most batch_chunk candidates. Row j of batch_rows_ holds k(x_c, x_j) for every
// candidate c, then is turned in place into row j of V = L^-1 K*: forward substitution across
// the whole chunk at once, with the candidate index innermost and contiguous.
template <std::size_t Capacity, std::size_t Dim>
template <KernelKind Kind>
void GaussianProcess<Capacity, Dim>::predict_chunk(std::span<const Point> x, double* mean,
                                                   double* variance) noexcept {
  const std::size_t count = x.size();
  const std::size_t n = size_;
  const double sf2 = config_.kernel.signal_variance;
  for (std::size_t c = 0; c < count; ++c) {
    for (std::size_t d = 0; d < Dim; ++d) batch_inputs_[d][c] = x[c][d];
  }
  std::array<double, batch_chunk> mean_sum{};
  std::array<double, batch_chunk> explained{};

  for (std::size_t j = 0; j < n; ++j) {
    double* row = &batch_rows_[j * batch_chunk];
    std::fill(row, row + count, 0.0);
    for (std::size_t d = 0; d < Dim; ++d) {
      const double xj = inputs_[d][j];
      const double s = inverse_squared_length_scales_[d];
      const double* xs = batch_inputs_[d].data();
      for (std::size_t c = 0; c < count; ++c) {
        const double u = xs[c] - xj;
        row[c] += u * u * s;
      }
    }
    for (std::size_t c = 0; c < count; ++c) row[c] = sf2 * correlation<Kind>(row[c]);

    const double* l = factor_row(j);
    for (std::size_t i = 0; i < j; ++i) {
      const double lji = l[i];
      const double* v = &batch_rows_[i * batch_chunk];
      for (std::size_t c = 0; c < count; ++c) row[c] -= lji * v[c];
    }
    const double inverse_pivot = inverse_pivots_[j];
    const double z = whitened_residuals_[j];
    for (std::size_t c = 0; c < count; ++c) {
      row[c] *= inverse_pivot;
      mean_sum[c] += z * row[c];
      explained[c] += row[c] * row[c];
    }
  }

  for (std::size_t c = 0; c < count; ++c) {
    mean[c] = mean_ + mean_sum[c];
    variance[c] = std::max(sf2 - explained[c], 0.0);
  }
}

}  // namespace erm::gp
