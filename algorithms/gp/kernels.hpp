#pragma once
// Stationary covariance kernels of the response GP (METHOD.md section 5): Matérn 5/2 (the
// decided default, as BoTorch's), Matérn 3/2 and squared exponential, each with a signal
// variance and one length-scale per input dimension (ARD).
//
// Every kernel is written as k(x, x') = sf2 * rho(r2), r2 = sum_d ((x_d - x'_d) / l_d)^2, and
// its gradient w.r.t. the first input as grad_x k = -sf2 * g(r2) * (x - x') / l^2, where
// g = -(1/r) d rho/dr. For these kernels g is a smooth function with a finite value at r = 0,
// so neither the value nor the gradient divides by r: coincident inputs are harmless.
//
// The radial functions are inline and branch-free per kernel so that loops over many inputs
// (the GP's kernel rows) vectorise; the runtime dispatch happens once, outside such loops.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "algorithms/gp/exp_nonpositive.hpp"

namespace erm::gp {

enum class KernelKind : std::uint8_t { matern52,
                                       matern32,
                                       squared_exponential };

// Stable, lower-case name for logs and JSON (never null).
const char* to_string(KernelKind kind) noexcept;

// Every kernel here is exactly 0.0 in double beyond this scaled distance (the Matérn
// exp(-sqrt(3) * 1000) underflows). Clamping r there keeps polynomial * exp from forming
// inf * 0 = NaN for inputs that are finite but astronomically far apart.
inline constexpr double max_scaled_distance = 1e3;

// sqrt(r2), capped at max_scaled_distance; a plain select (not std::min on references) so
// that loops over it vectorise.
inline double clamped_scaled_distance(double r2) noexcept {
  const double r = std::sqrt(r2);
  return r < max_scaled_distance ? r : max_scaled_distance;
}

// rho(r2), the kernel per unit signal variance (rho(0) = 1), and g(r2) = -(1/r) d rho/dr, the
// factor in grad_x k = -sf2 * g * (x - x') / l^2, finite at r = 0. Together, sharing one exp.
//   SE:   rho = exp(-r^2/2)                          g = exp(-r^2/2)
//   M3/2: rho = (1 + s) e^-s,          s = sqrt(3) r  g = 3 e^-s
//   M5/2: rho = (1 + s + s^2/3) e^-s,  s = sqrt(5) r  g = (5/3) (1 + s) e^-s
struct RadialTerms {
  double correlation;
  double radial_factor;
};

template <KernelKind Kind>
inline RadialTerms radial_terms(double r2) noexcept {
  if constexpr (Kind == KernelKind::squared_exponential) {
    const double e = exp_nonpositive(-0.5 * r2);
    return {e, e};
  } else if constexpr (Kind == KernelKind::matern32) {
    const double s = std::sqrt(3.0) * clamped_scaled_distance(r2);
    const double e = exp_nonpositive(-s);
    return {(1.0 + s) * e, 3.0 * e};
  } else {
    const double s = std::sqrt(5.0) * clamped_scaled_distance(r2);
    const double e = exp_nonpositive(-s);
    return {(1.0 + s + s * s / 3.0) * e, (5.0 / 3.0) * (1.0 + s) * e};
  }
}

// The Hessian of a kernel needs g'(r2) = dg / d(r2) as well:
//   grad_x^2 k = -sf2 [ g Lambda + 2 g' (Lambda u)(Lambda u)^T ],  u = x - x', Lambda = diag(1 / l^2)
//   SE:   g' = -e^(-r^2/2) / 2
//   M5/2: g' = -(25/6) e^-s
// Matern 3/2 is only once differentiable where two inputs meet (its g' grows like 1/r): it has
// no curvature, and callers fall back to quasi-Newton.
template <KernelKind Kind>
inline constexpr bool has_curvature = Kind != KernelKind::matern32;

struct CurvatureTerms {
  double correlation;
  double radial_factor;
  double radial_factor_slope;  // g'(r2)
};

template <KernelKind Kind>
inline CurvatureTerms curvature_terms(double r2) noexcept {
  static_assert(has_curvature<Kind>);
  if constexpr (Kind == KernelKind::squared_exponential) {
    const double e = exp_nonpositive(-0.5 * r2);
    return {e, e, -0.5 * e};
  } else {
    const double s = std::sqrt(5.0) * clamped_scaled_distance(r2);
    const double e = exp_nonpositive(-s);
    return {(1.0 + s + s * s / 3.0) * e, (5.0 / 3.0) * (1.0 + s) * e, -(25.0 / 6.0) * e};
  }
}

// The unused half folds away once inlined.
template <KernelKind Kind>
inline double correlation(double r2) noexcept {
  return radial_terms<Kind>(r2).correlation;
}

template <KernelKind Kind>
inline double radial_factor(double r2) noexcept {
  return radial_terms<Kind>(r2).radial_factor;
}

inline double correlation(KernelKind kind, double r2) noexcept {
  switch (kind) {
    case KernelKind::matern32: return correlation<KernelKind::matern32>(r2);
    case KernelKind::squared_exponential: return correlation<KernelKind::squared_exponential>(r2);
    case KernelKind::matern52: break;
  }
  return correlation<KernelKind::matern52>(r2);
}

inline double radial_factor(KernelKind kind, double r2) noexcept {
  switch (kind) {
    case KernelKind::matern32: return radial_factor<KernelKind::matern32>(r2);
    case KernelKind::squared_exponential: return radial_factor<KernelKind::squared_exponential>(r2);
    case KernelKind::matern52: break;
  }
  return radial_factor<KernelKind::matern52>(r2);
}

// Calls visit(std::integral_constant<KernelKind, kind>{}), turning the runtime kind into a
// compile-time one for the loops inside.
template <class Visitor>
decltype(auto) visit_kernel(KernelKind kind, Visitor&& visit) {
  switch (kind) {
    case KernelKind::matern32:
      return visit(std::integral_constant<KernelKind, KernelKind::matern32>{});
    case KernelKind::squared_exponential:
      return visit(std::integral_constant<KernelKind, KernelKind::squared_exponential>{});
    case KernelKind::matern52: break;
  }
  return visit(std::integral_constant<KernelKind, KernelKind::matern52>{});
}

// The hyperparameters a fit may change. Defaults: METHOD.md section 5 (prior variance 0.01,
// length-scale fixed and configurable; 0.3 is close to the mode 1/3 of BoTorch's Gamma(3, 6)
// prior and is to be tuned).
template <std::size_t Dim>
struct KernelParameters {
  KernelKind kind = KernelKind::matern52;
  double signal_variance = 0.01;  // sf2 = k(x, x)
  std::array<double, Dim> length_scales = [] {
    std::array<double, Dim> l{};
    l.fill(0.3);
    return l;
  }();
};

template <std::size_t Dim>
inline double scaled_squared_distance(const KernelParameters<Dim>& p,
                                      const std::array<double, Dim>& x,
                                      const std::array<double, Dim>& x_prime) noexcept {
  double r2 = 0.0;
  for (std::size_t d = 0; d < Dim; ++d) {
    const double u = (x[d] - x_prime[d]) / p.length_scales[d];
    r2 += u * u;
  }
  return r2;
}

// k(x, x').
template <std::size_t Dim>
inline double kernel(const KernelParameters<Dim>& p, const std::array<double, Dim>& x,
                     const std::array<double, Dim>& x_prime) noexcept {
  return p.signal_variance * correlation(p.kind, scaled_squared_distance(p, x, x_prime));
}

// grad_x k(x, x'), w.r.t. the first input; zero at x = x'.
template <std::size_t Dim>
inline std::array<double, Dim> kernel_gradient(const KernelParameters<Dim>& p,
                                               const std::array<double, Dim>& x,
                                               const std::array<double, Dim>& x_prime) noexcept {
  const double g =
      p.signal_variance * radial_factor(p.kind, scaled_squared_distance(p, x, x_prime));
  std::array<double, Dim> gradient{};
  for (std::size_t d = 0; d < Dim; ++d) {
    gradient[d] = -g * (x[d] - x_prime[d]) / (p.length_scales[d] * p.length_scales[d]);
  }
  return gradient;
}

}  // namespace erm::gp
