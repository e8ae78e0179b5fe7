#pragma once
// Configuration of the response GP (METHOD.md section 5): kernel hyperparameters, the fixed
// observation-noise variance and the prior mean. Defaults are the decided values.

#include <cmath>
#include <cstddef>

#include "algorithms/gp/kernels.hpp"
#include "hal/base/status.hpp"

namespace erm::gp {

template <std::size_t Dim>
struct GpConfig {
  KernelParameters<Dim> kernel{};
  double noise_variance = 0.01;  // sn2, fixed (never fitted)
  double prior_mean = 0.0;       // constant prior mean m; 0 is the decided zero-mean GP
};

// invalid_argument unless every variance and length-scale is finite and > 0, the prior mean is
// finite and the kernel kind is known.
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
  return valid ? base::Status::ok : base::Status::invalid_argument;
}

}  // namespace erm::gp
