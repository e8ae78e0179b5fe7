#pragma once
// The parameter block's starting point and the noise of the reparameterisation, both seeded
// through SplitMix64 so a training run repeats on any machine.

#include <cstdint>
#include <span>

#include "hal/base/split_mix.hpp"

namespace erm::vae {

// PyTorch's default initialisation of Conv2d, ConvTranspose2d and Linear (kaiming_uniform with
// a = sqrt(5)): weights and biases uniform in +-1/sqrt(fan_in), where fan_in is
// weight.size(1) * kernel area: in_channels for Conv2d, out_channels for ConvTranspose2d
// (PyTorch's rule, kept), in_features for Linear. `params` has kParameterCount values.
void initialise_parameters(std::span<float> params, std::uint64_t seed) noexcept;

// Standard normal values (Box-Muller), for z = mu + sigma * eps.
void fill_standard_normal(std::span<float> values, base::SplitMix64& rng) noexcept;

}  // namespace erm::vae
