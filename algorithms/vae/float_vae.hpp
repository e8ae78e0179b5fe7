#pragma once
// Float inference of the VAE on one camera frame: encode, decode, e_t. All buffers are members
// sized at compile time from the architecture, so after construction (which copies the
// parameters) a frame costs no heap allocation. About 2.5 MB: construct it once, on the heap.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/vae/vae_network.hpp"
#include "hal/base/split_mix.hpp"
#include "hal/base/status.hpp"
#include "hal/types/image.hpp"

namespace erm::vae {

class FloatVae {
 public:
  static constexpr std::size_t kWorkspaceValues = Workspace::plan(1).forward_end;

  // `params`: kParameterCount values in the port's order.
  explicit FloatVae(std::vector<float> params);

  // z = mu (the default), or z = mu + sigma * eps with eps drawn from a generator seeded here.
  void sample_latent(std::uint64_t seed) noexcept;
  void use_mean_latent() noexcept { sampling_ = false; }

  // Reconstructs `frame` and returns e_t (summed squared error on [0, 1]); not_finite if the model produced
  // NaN or Inf.
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept;

  // The last frame's reconstruction, HWC in [0, 1] (hal::Image's layout), and its latent.
  std::span<const float> reconstruction() const noexcept { return reconstruction_hwc_; }
  std::span<const float> mu() const noexcept { return {network_.mu(), kLatentSize}; }
  std::span<const float> logsigma() const noexcept { return {network_.logsigma(), kLatentSize}; }

  std::span<const float> parameters() const noexcept { return params_; }

 private:
  std::vector<float> params_;
  std::array<float, kWorkspaceValues> workspace_{};
  std::array<float, kImageValues> reconstruction_hwc_{};
  VaeNetwork<float> network_;
  base::SplitMix64 rng_{0};
  bool sampling_ = false;
};

}  // namespace erm::vae
