#pragma once
// The acquisition of the response (METHOD.md section 5): minimise the penalised error-rate
// <=> maximise UCB(a) = -mu(a) + sqrt(beta * sigma^2(a)) over a in [0, 1]^2, with mu and
// sigma^2 the GP's latent posterior (no observation noise). With beta = 0 (from the sixth
// step on) only the mean is needed, and the cheaper mean-only GP calls are used.

#include <array>
#include <span>

#include "algorithms/gp/gaussian_process.hpp"
#include "hal/base/status.hpp"

namespace erm::bo {

using ActionPoint = std::array<double, 2>;  // [a1, a2]
inline constexpr std::size_t kMaxResponseSteps = 30;
using ResponseGp = gp::GaussianProcess<kMaxResponseSteps, 2>;

class UcbAcquisition {
 public:
  // beta >= 0 (the schedule guarantees it). The GP is read, and its batch scratch used.
  UcbAcquisition(ResponseGp& gp, double beta) noexcept;

  double beta() const noexcept { return beta_; }
  const ResponseGp& gp() const noexcept { return gp_; }

  // UCB at many candidates; spans of equal length.
  base::Status evaluate(std::span<const ActionPoint> candidates, std::span<double> value) noexcept;

  // UCB and its gradient at one point. Where sigma^2 is ~0 the exploration term has no
  // gradient (sqrt is not differentiable at 0) and only the mean's is used.
  double value_and_gradient(const ActionPoint& a, ActionPoint& gradient) const noexcept;

  // True where UCB has a Hessian: beta = 0 (UCB = -mu) and a twice-differentiable kernel.
  bool has_curvature() const noexcept;
  // UCB, its gradient and Hessian (row-major 2 x 2). Precondition: has_curvature().
  double value_gradient_hessian(const ActionPoint& a, ActionPoint& gradient,
                                std::array<double, 4>& hessian) const noexcept;

 private:
  ResponseGp& gp_;
  double beta_;
  double sqrt_beta_;
};

}  // namespace erm::bo
