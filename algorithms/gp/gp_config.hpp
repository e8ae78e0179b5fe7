#pragma once
// Configuration of the response GP (METHOD.md section 5): kernel hyperparameters, the fixed
// observation-noise variance and the constant mean. GpConfig's own defaults are a plain
// zero-mean GP; the responder's decided configuration is bo::default_response_gp().

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "algorithms/gp/kernels.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

// How the GP's constant mean m is set.
enum class MeanKind : std::uint8_t {
  fixed,        // m = prior_mean, whatever the data
  ml_constant,  // BoTorch's ConstantMean at its maximum-likelihood value given the kernel,
                // m = 1^T A^-1 y / 1^T A^-1 1 with A = K + diag(sn2 + jitter); 0 with no data
                // (METHOD.md section 8, D2). prior_mean is not used.
};

// Stable, lower-case name for logs and JSON (never null).
inline const char* to_string(MeanKind kind) noexcept {
  switch (kind) {
    case MeanKind::fixed: return "fixed";
    case MeanKind::ml_constant: return "ml_constant";
  }
  return "unknown";
}

template <std::size_t Dim>
struct GpConfig {
  KernelParameters<Dim> kernel{};
  double noise_variance = 0.01;  // sn2, fixed (never fitted)
  MeanKind mean_kind = MeanKind::fixed;
  double prior_mean = 0.0;  // m in the fixed mode; 0 there is the zero-mean GP
};

// invalid_argument unless every variance and length-scale is finite and > 0, the prior mean is
// finite and the kernel and mean kinds are known.
template <std::size_t Dim>
base::Status validate(const GpConfig<Dim>& config) noexcept {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  bool valid = positive(config.kernel.signal_variance) && positive(config.noise_variance) &&
               std::isfinite(config.prior_mean);
  for (const double l : config.kernel.length_scales) valid = valid && positive(l);
  switch (config.kernel.kind) {
    case KernelKind::matern52:
    case KernelKind::matern32:
    case KernelKind::squared_exponential: break;
    default: valid = false;
  }
  switch (config.mean_kind) {
    case MeanKind::fixed:
    case MeanKind::ml_constant: break;
    default: valid = false;
  }
  return valid ? base::Status::ok : base::Status::invalid_argument;
}

}  // namespace erm::gp
