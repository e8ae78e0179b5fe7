#include "algorithms/vae/parameters.hpp"

#include <cmath>
#include <numbers>

#include "algorithms/vae/vae_architecture.hpp"

namespace erm::vae {

void initialise_parameters(std::span<float> params, std::uint64_t seed) noexcept {
  base::SplitMix64 rng(seed);
  for (std::size_t t = 0; t < kTensors.size(); t += 2) {
    const TensorInfo& weight = kTensors[t];
    int fan_in = weight.shape[1];
    for (int d = 2; d < weight.rank; ++d) fan_in *= weight.shape[static_cast<std::size_t>(d)];
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    for (const TensorInfo* tensor : {&kTensors[t], &kTensors[t + 1]})
      for (std::size_t k = 0; k < tensor->count; ++k)
        params[tensor->offset + k] = static_cast<float>(bound * (2.0 * rng.uniform() - 1.0));
  }
}

void fill_standard_normal(std::span<float> values, base::SplitMix64& rng) noexcept {
  for (std::size_t k = 0; k < values.size(); k += 2) {
    const double u1 = 1.0 - rng.uniform();  // (0, 1]: log is finite
    const double u2 = rng.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    values[k] = static_cast<float>(r * std::cos(2.0 * std::numbers::pi * u2));
    if (k + 1 < values.size()) values[k + 1] = static_cast<float>(r * std::sin(2.0 * std::numbers::pi * u2));
  }
}

}  // namespace erm::vae
