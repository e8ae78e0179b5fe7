#include "algorithms/bo/acquisition.hpp"

#include <cmath>

namespace erm::bo {

UcbAcquisition::UcbAcquisition(ResponseGp& gp, double beta) noexcept
    : gp_(gp), beta_(beta > 0.0 ? beta : 0.0), sqrt_beta_(std::sqrt(beta_)) {}

base::Status UcbAcquisition::evaluate(std::span<const ActionPoint> candidates, std::span<double> value) noexcept {
  if (candidates.size() != value.size()) return base::Status::size_mismatch;
  if (beta_ == 0.0) {
    const base::Status status = gp_.predict_mean_batch(candidates, value);
    for (double& v : value) v = -v;
    return status;
  }
  // The batch call needs somewhere for the variances: reuse `value` chunk by chunk.
  constexpr std::size_t kChunk = ResponseGp::batch_chunk;
  std::array<double, kChunk> mean{};
  for (std::size_t first = 0; first < candidates.size(); first += kChunk) {
    const std::size_t n = std::min(kChunk, candidates.size() - first);
    const auto out = value.subspan(first, n);
    const base::Status status = gp_.predict_batch(candidates.subspan(first, n), std::span(mean.data(), n), out);
    if (status != base::Status::ok) return status;
    for (std::size_t k = 0; k < n; ++k) out[k] = -mean[k] + sqrt_beta_ * std::sqrt(out[k]);
  }
  return base::Status::ok;
}

double UcbAcquisition::value_and_gradient(const ActionPoint& a, ActionPoint& gradient) const noexcept {
  if (beta_ == 0.0) {
    const auto mean = gp_.predict_mean(a);
    gradient = {-mean.value().gradient[0], -mean.value().gradient[1]};
    return -mean.value().mean;
  }
  const auto p = gp_.predict(a).value();
  const double sigma = std::sqrt(p.variance);
  double value = -p.mean + sqrt_beta_ * sigma;
  // d sqrt(beta s2) = sqrt(beta) ds2 / (2 sigma); below ~1e-150 sigma is treated as 0.
  const double scale = sigma > 1e-150 ? sqrt_beta_ / (2.0 * sigma) : 0.0;
  for (std::size_t d = 0; d < 2; ++d) gradient[d] = -p.mean_gradient[d] + scale * p.variance_gradient[d];
  return value;
}

bool UcbAcquisition::has_curvature() const noexcept {
  return beta_ == 0.0 && gp_.config().kernel.kind != gp::KernelKind::matern32;
}

double UcbAcquisition::value_gradient_hessian(const ActionPoint& a, ActionPoint& gradient,
                                              std::array<double, 4>& hessian) const noexcept {
  const auto c = gp_.predict_mean_curvature(a).value();
  gradient = {-c.gradient[0], -c.gradient[1]};
  hessian = {-c.hessian[0][0], -c.hessian[0][1], -c.hessian[1][0], -c.hessian[1][1]};
  return -c.mean;
}

}  // namespace erm::bo
