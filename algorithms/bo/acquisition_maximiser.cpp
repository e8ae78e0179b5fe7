#include "algorithms/bo/acquisition_maximiser.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace erm::bo {
namespace {

constexpr double kLower = 0.0;
constexpr double kUpper = 1.0;
constexpr double kArmijo = 1e-4;      // sufficient-decrease constant of the line search
constexpr double kStepTolerance = 1e-10;
constexpr double kFirstStep = 0.05;   // first quasi-Newton step length, in action units

double dot(const ActionPoint& u, const ActionPoint& v) noexcept { return u[0] * v[0] + u[1] * v[1]; }

ActionPoint project(const ActionPoint& x) noexcept {
  return {std::clamp(x[0], kLower, kUpper), std::clamp(x[1], kLower, kUpper)};
}

// Inverse-Hessian approximation of the 2-D problem, symmetric.
struct InverseHessian {
  double h00, h01, h11;
  ActionPoint times(const ActionPoint& v) const noexcept {
    return {h00 * v[0] + h01 * v[1], h01 * v[0] + h11 * v[1]};
  }
  // BFGS: H <- (I - rho s y^T) H (I - rho y s^T) + rho s s^T, rho = 1 / (y^T s).
  void update(const ActionPoint& s, const ActionPoint& y) noexcept {
    const double sy = dot(s, y);
    if (!(sy > 1e-300)) return;  // curvature condition fails: keep H positive definite
    const double rho = 1.0 / sy;
    const ActionPoint hy = times(y);
    const double yhy = dot(y, hy);
    const double c = rho * rho * yhy + rho;
    h00 += c * s[0] * s[0] - rho * (hy[0] * s[0] + s[0] * hy[0]);
    h01 += c * s[0] * s[1] - rho * (hy[0] * s[1] + s[0] * hy[1]);
    h11 += c * s[1] * s[1] - rho * (hy[1] * s[1] + s[1] * hy[1]);
  }
};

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
  // UCB = -mu = -(m + sum_j alpha_j k(c, x_j)).
  const ResponseGp& gp = acquisition.gp();
  update_kernel_cache(gp);
  const auto alpha = gp.weights();
  std::fill(values.begin(), values.end(), -gp.config().prior_mean);
  for (std::size_t j = 0; j < alpha.size(); ++j) {
    const double a = alpha[j];
    const double* column = &kernel_cache_[j * kMaxCandidates];
    for (std::size_t c = 0; c < candidate_count_; ++c) values[c] -= a * column[c];
  }
}

AcquisitionMaximum AcquisitionMaximiser::maximise(UcbAcquisition& acquisition) noexcept {
  scan(acquisition);
  const std::span<const double> values(values_.data(), candidate_count_);

  // The R best candidates, in rank order; strict > keeps the lower index on ties.
  std::array<std::size_t, kMaxStarts> starts{};
  std::size_t start_count = 0;
  for (std::size_t k = 0; k < candidate_count_; ++k) {
    std::size_t rank = start_count;
    while (rank > 0 && values[k] > values[starts[rank - 1]]) --rank;
    if (rank >= config_.refine_starts) continue;
    const std::size_t last = std::min(start_count, config_.refine_starts - 1);
    for (std::size_t m = last; m > rank; --m) starts[m] = starts[m - 1];
    starts[rank] = k;
    start_count = std::min(start_count + 1, config_.refine_starts);
  }

  AcquisitionMaximum best;
  best.value = -HUGE_VAL;
  std::size_t evaluations = 0;
  for (std::size_t r = 0; r < start_count; ++r) {
    const AcquisitionMaximum refined = refine(acquisition, candidates_[starts[r]]);
    evaluations += refined.evaluations;
    if (refined.value > best.value) best = refined;
  }
  best.evaluations = evaluations;
  return best;
}

// Minimises f = -UCB from `start`. Coordinates at a bound whose gradient points out of the box
// are held fixed for the step; the others take the quasi-Newton direction, and the trial point
// is projected back into the box.
AcquisitionMaximum AcquisitionMaximiser::refine(const UcbAcquisition& acquisition, ActionPoint start) const noexcept {
  ActionPoint x = start;
  ActionPoint grad{};
  double f = -acquisition.value_and_gradient(x, grad);
  grad = {-grad[0], -grad[1]};
  std::size_t evaluations = 1;

  const double grad_norm = std::max(std::abs(grad[0]), std::abs(grad[1]));
  const double h0 = grad_norm > 0.0 ? kFirstStep / grad_norm : 1.0;
  InverseHessian h{h0, 0.0, h0};

  for (std::size_t iteration = 0; iteration < config_.max_iterations; ++iteration) {
    bool fixed[2];
    for (std::size_t d = 0; d < 2; ++d) {
      fixed[d] = (x[d] <= kLower && grad[d] > 0.0) || (x[d] >= kUpper && grad[d] < 0.0);
    }
    if (fixed[0] && fixed[1]) break;  // a corner that is a constrained minimum

    ActionPoint p{};
    if (!fixed[0] && !fixed[1]) {
      const ActionPoint hg = h.times(grad);
      p = {-hg[0], -hg[1]};
    } else {
      const std::size_t free = fixed[0] ? 1 : 0;  // one free coordinate: a 1-D Newton-like step
      p[free] = -(free == 0 ? h.h00 : h.h11) * grad[free];
    }
    if (dot(p, grad) >= 0.0) p = {fixed[0] ? 0.0 : -h0 * grad[0], fixed[1] ? 0.0 : -h0 * grad[1]};
    if (p[0] == 0.0 && p[1] == 0.0) break;  // stationary

    double alpha = 1.0;
    bool accepted = false;
    ActionPoint x_new{}, grad_new{};
    double f_new = 0.0;
    for (std::size_t halving = 0; halving < kMaxLineSearchHalvings; ++halving, alpha *= 0.5) {
      x_new = project({x[0] + alpha * p[0], x[1] + alpha * p[1]});
      const ActionPoint s{x_new[0] - x[0], x_new[1] - x[1]};
      if (std::max(std::abs(s[0]), std::abs(s[1])) < kStepTolerance) break;
      f_new = -acquisition.value_and_gradient(x_new, grad_new);
      grad_new = {-grad_new[0], -grad_new[1]};
      ++evaluations;
      if (f_new <= f + kArmijo * dot(grad, s)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;

    const ActionPoint s{x_new[0] - x[0], x_new[1] - x[1]};
    h.update(s, {grad_new[0] - grad[0], grad_new[1] - grad[1]});
    x = x_new;
    f = f_new;
    grad = grad_new;
    if (std::max(std::abs(s[0]), std::abs(s[1])) < kStepTolerance) break;
  }
  return {x, -f, evaluations};
}

}  // namespace erm::bo
