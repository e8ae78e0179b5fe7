#include "algorithms/bo/acquisition_maximiser.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace erm::bo {
namespace {

constexpr double kLower = 0.0;
constexpr double kUpper = 1.0;
constexpr double kArmijo = 1e-4;  // sufficient-decrease constant of the line search
constexpr double kStepTolerance = 1e-7;
constexpr double kFirstStep = 0.05;  // first quasi-Newton step length, in action units
// A Newton step longer than this leaves the region where the quadratic model holds (the
// length-scale is 0.1): such steps are shortened rather than cut back by the line search.
constexpr double kMaxStep = 0.1;

double dot(const ActionPoint& u, const ActionPoint& v) noexcept { return u[0] * v[0] + u[1] * v[1]; }

ActionPoint project(const ActionPoint& x) noexcept {
  return {std::clamp(x[0], kLower, kUpper), std::clamp(x[1], kLower, kUpper)};
}

// A symmetric 2 x 2 matrix: the Hessian of f (Newton) or BFGS's inverse-Hessian estimate.
struct SymmetricMatrix {
  double m00, m01, m11;
  ActionPoint times(const ActionPoint& v) const noexcept {
    return {m00 * v[0] + m01 * v[1], m01 * v[0] + m11 * v[1]};
  }
  // BFGS on an inverse Hessian: H <- (I - rho s y^T) H (I - rho y s^T) + rho s s^T, rho = 1 / (y^T s).
  void bfgs_update(const ActionPoint& s, const ActionPoint& y) noexcept {
    const double sy = dot(s, y);
    if (!(sy > 1e-300)) return;  // curvature condition fails: keep H positive definite
    const double rho = 1.0 / sy;
    const ActionPoint hy = times(y);
    const double c = rho * rho * dot(y, hy) + rho;
    m00 += c * s[0] * s[0] - rho * (hy[0] * s[0] + s[0] * hy[0]);
    m01 += c * s[0] * s[1] - rho * (hy[0] * s[1] + s[0] * hy[1]);
    m11 += c * s[1] * s[1] - rho * (hy[1] * s[1] + s[1] * hy[1]);
  }
};

// -H^-1 g on the free coordinates; zero (the caller then takes steepest descent) where the
// Hessian restricted to them is not positive definite.
ActionPoint newton_direction(const SymmetricMatrix& h, const ActionPoint& g, const bool fixed[2]) noexcept {
  if (!fixed[0] && !fixed[1]) {
    const double det = h.m00 * h.m11 - h.m01 * h.m01;
    if (!(h.m00 > 0.0 && det > 0.0)) return {0.0, 0.0};
    return {-(h.m11 * g[0] - h.m01 * g[1]) / det, -(h.m00 * g[1] - h.m01 * g[0]) / det};
  }
  const std::size_t free = fixed[0] ? 1 : 0;
  const double curvature = free == 0 ? h.m00 : h.m11;
  ActionPoint p{0.0, 0.0};
  if (curvature > 0.0) p[free] = -g[free] / curvature;
  return p;
}

// -H g with BFGS's inverse-Hessian estimate on the free coordinates.
ActionPoint quasi_newton_direction(const SymmetricMatrix& inverse, const ActionPoint& g, const bool fixed[2]) noexcept {
  if (!fixed[0] && !fixed[1]) {
    const ActionPoint hg = inverse.times(g);
    return {-hg[0], -hg[1]};
  }
  const std::size_t free = fixed[0] ? 1 : 0;
  ActionPoint p{0.0, 0.0};
  p[free] = -(free == 0 ? inverse.m00 : inverse.m11) * g[free];
  return p;
}

}  // namespace

AcquisitionMaximiser::AcquisitionMaximiser() noexcept { (void)configure(MaximiserConfig{}); }

base::Status validate(const MaximiserConfig& c) noexcept {
  using M = AcquisitionMaximiser;
  const std::size_t g = c.grid_points_per_axis;
  const bool ok = g >= 2 && g <= M::kMaxGridPointsPerAxis && c.refine_starts >= 1 &&
                  c.refine_starts <= M::kMaxStarts && c.refine_starts <= g * g &&
                  c.max_iterations <= M::kMaxIterations;
  return ok ? base::Status::ok : base::Status::invalid_argument;
}

base::Status AcquisitionMaximiser::configure(const MaximiserConfig& c) noexcept {
  if (validate(c) != base::Status::ok) return base::Status::invalid_argument;
  const std::size_t g = c.grid_points_per_axis;
  config_ = c;
  candidate_count_ = g * g;
  cached_count_ = 0;
  for (std::size_t i = 0; i < g; ++i) {
    for (std::size_t j = 0; j < g; ++j) {
      candidates_[i * g + j] = {static_cast<double>(i) / static_cast<double>(g - 1),
                                static_cast<double>(j) / static_cast<double>(g - 1)};
    }
  }
  return base::Status::ok;
}

namespace {
bool same_kernel(const gp::KernelParameters<2>& a, const gp::KernelParameters<2>& b) noexcept {
  return a.kind == b.kind && a.signal_variance == b.signal_variance && a.length_scales == b.length_scales;
}
}  // namespace

// Keeps the cached columns of points that are unchanged (same position, same kernel) and
// computes the rest: one column per step in a response.
void AcquisitionMaximiser::update_kernel_cache(const ResponseGp& gp) noexcept {
  const auto& kernel = gp.config().kernel;
  if (!same_kernel(kernel, cached_kernel_)) cached_count_ = 0;
  cached_kernel_ = kernel;
  std::size_t valid = 0;
  while (valid < cached_count_ && valid < gp.size() && cached_points_[valid] == gp.point(valid)) ++valid;
  const double w0 = 1.0 / (kernel.length_scales[0] * kernel.length_scales[0]);
  const double w1 = 1.0 / (kernel.length_scales[1] * kernel.length_scales[1]);
  for (std::size_t j = valid; j < gp.size(); ++j) {
    const ActionPoint x = gp.point(j);
    double* column = &kernel_cache_[j * kMaxCandidates];
    for (std::size_t c = 0; c < candidate_count_; ++c) {
      const double u0 = candidates_[c][0] - x[0];
      const double u1 = candidates_[c][1] - x[1];
      column[c] = u0 * u0 * w0 + u1 * u1 * w1;
    }
    gp::visit_kernel(kernel.kind, [&](auto kind) {
      for (std::size_t c = 0; c < candidate_count_; ++c) {
        column[c] = kernel.signal_variance * gp::correlation<decltype(kind)::value>(column[c]);
      }
    });
    cached_points_[j] = x;
  }
  cached_count_ = gp.size();
}

void AcquisitionMaximiser::scan(UcbAcquisition& acquisition) noexcept {
  const std::span<double> values(values_.data(), candidate_count_);
  if (acquisition.beta() > 0.0) {
    (void)acquisition.evaluate(std::span<const ActionPoint>(candidates_.data(), candidate_count_), values);
    return;
  }
  // UCB = -mu = -(m + sum_j alpha_j k(c, x_j)), m the GP's constant mean in use (fixed or ML).
  const ResponseGp& gp = acquisition.gp();
  update_kernel_cache(gp);
  const auto alpha = gp.weights();
  std::fill(values.begin(), values.end(), -gp.constant_mean());
  for (std::size_t j = 0; j < alpha.size(); ++j) {
    const double a = alpha[j];
    const double* column = &kernel_cache_[j * kMaxCandidates];
    for (std::size_t c = 0; c < candidate_count_; ++c) values[c] -= a * column[c];
  }
}

AcquisitionMaximum AcquisitionMaximiser::maximise(UcbAcquisition& acquisition) noexcept {
  scan(acquisition);
  const std::span<const double> values(values_.data(), candidate_count_);

  // The kMaxRanked best candidates, in rank order; strict > keeps the lower index on ties.
  std::array<std::size_t, kMaxRanked> ranked{};
  std::size_t ranked_count = 0;
  for (std::size_t k = 0; k < candidate_count_; ++k) {
    std::size_t rank = ranked_count;
    while (rank > 0 && values[k] > values[ranked[rank - 1]]) --rank;
    if (rank >= kMaxRanked) continue;
    const std::size_t last = std::min(ranked_count, kMaxRanked - 1);
    for (std::size_t m = last; m > rank; --m) ranked[m] = ranked[m - 1];
    ranked[rank] = k;
    ranked_count = std::min(ranked_count + 1, kMaxRanked);
  }

  // Refine up to R of them in rank order, skipping a candidate within 1.5 grid spacings of
  // where an earlier refinement ended: it lies in that basin and would find the same point.
  const double near = 0.6 / static_cast<double>(config_.grid_points_per_axis - 1);
  std::array<ActionPoint, kMaxStarts> ends{};
  std::size_t refined_count = 0;
  AcquisitionMaximum best;
  best.value = -HUGE_VAL;
  std::size_t evaluations = 0;
  for (std::size_t r = 0; r < ranked_count && refined_count < config_.refine_starts; ++r) {
    const ActionPoint& start = candidates_[ranked[r]];
    bool known_basin = false;
    for (std::size_t e = 0; e < refined_count && !known_basin; ++e) {
      known_basin = std::abs(ends[e][0] - start[0]) < near && std::abs(ends[e][1] - start[1]) < near;
    }
    if (known_basin) continue;
    const AcquisitionMaximum refined = refine(acquisition, start);
    ends[refined_count++] = refined.at;
    evaluations += refined.evaluations;
    if (refined.value > best.value) best = refined;
  }
  best.evaluations = evaluations;
  return best;
}

// Minimises f = -UCB from `start`. Coordinates at a bound whose gradient points out of the box
// are held fixed for the step; the others take a Newton direction (exact Hessian where UCB has
// one: beta = 0 and a twice-differentiable kernel) or a BFGS one, and the trial point is
// projected back into the box. Where the Hessian is not positive definite the step falls back
// to steepest descent.
AcquisitionMaximum AcquisitionMaximiser::refine(const UcbAcquisition& acquisition, ActionPoint start) const noexcept {
  const bool newton = acquisition.has_curvature();
  SymmetricMatrix hessian{};  // of f; Newton only
  const auto evaluate = [&](const ActionPoint& at, ActionPoint& grad, SymmetricMatrix& hess) {
    double ucb = 0.0;
    if (newton) {
      std::array<double, 4> h{};
      ucb = acquisition.value_gradient_hessian(at, grad, h);
      hess = {-h[0], -h[1], -h[3]};
    } else {
      ucb = acquisition.value_and_gradient(at, grad);
    }
    grad = {-grad[0], -grad[1]};
    return -ucb;
  };

  ActionPoint x = start;
  ActionPoint grad{};
  double f = evaluate(x, grad, hessian);
  std::size_t evaluations = 1;

  const double grad_norm = std::max(std::abs(grad[0]), std::abs(grad[1]));
  const double h0 = grad_norm > 0.0 ? kFirstStep / grad_norm : 1.0;
  SymmetricMatrix inverse{h0, 0.0, h0};  // BFGS only

  for (std::size_t iteration = 0; iteration < config_.max_iterations; ++iteration) {
    bool fixed[2];
    for (std::size_t d = 0; d < 2; ++d) {
      fixed[d] = (x[d] <= kLower && grad[d] > 0.0) || (x[d] >= kUpper && grad[d] < 0.0);
    }
    if (fixed[0] && fixed[1]) break;  // a corner that is a constrained minimum

    ActionPoint p = newton ? newton_direction(hessian, grad, fixed) : quasi_newton_direction(inverse, grad, fixed);
    if (dot(p, grad) >= 0.0) p = {fixed[0] ? 0.0 : -h0 * grad[0], fixed[1] ? 0.0 : -h0 * grad[1]};
    const double length = std::max(std::abs(p[0]), std::abs(p[1]));
    if (length < kStepTolerance) break;  // converged (or stationary): no step worth evaluating
    if (length > kMaxStep) p = {p[0] * kMaxStep / length, p[1] * kMaxStep / length};

    double alpha = 1.0;
    bool accepted = false;
    ActionPoint x_new{}, grad_new{};
    SymmetricMatrix hessian_new{};
    double f_new = 0.0;
    for (std::size_t halving = 0; halving < kMaxLineSearchHalvings; ++halving, alpha *= 0.5) {
      x_new = project({x[0] + alpha * p[0], x[1] + alpha * p[1]});
      const ActionPoint s{x_new[0] - x[0], x_new[1] - x[1]};
      if (std::max(std::abs(s[0]), std::abs(s[1])) < kStepTolerance) break;
      f_new = evaluate(x_new, grad_new, hessian_new);
      ++evaluations;
      if (f_new <= f + kArmijo * dot(grad, s)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;

    const ActionPoint s{x_new[0] - x[0], x_new[1] - x[1]};
    if (!newton) {
      const ActionPoint y{grad_new[0] - grad[0], grad_new[1] - grad[1]};
      if (iteration == 0 && dot(s, y) > 0.0) {
        // Rescale the initial guess by the curvature just seen (Nocedal & Wright, eq. 6.20).
        const double gamma = dot(s, y) / dot(y, y);
        inverse = {gamma, 0.0, gamma};
      }
      inverse.bfgs_update(s, y);
    }
    x = x_new;
    f = f_new;
    grad = grad_new;
    hessian = hessian_new;
    if (std::max(std::abs(s[0]), std::abs(s[1])) < kStepTolerance) break;
  }
  return {x, -f, evaluations};
}

}  // namespace erm::bo
