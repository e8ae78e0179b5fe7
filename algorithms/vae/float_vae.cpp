#include "algorithms/vae/float_vae.hpp"

#include "algorithms/detection/reconstruction_error.hpp"
#include "algorithms/vae/parameters.hpp"

namespace erm::vae {

FloatVae::FloatVae(std::vector<float> params) : params_(std::move(params)), network_(1, workspace_) {}

void FloatVae::sample_latent(std::uint64_t seed) noexcept {
  rng_ = base::SplitMix64(seed);
  sampling_ = true;
}

base::Result<double> FloatVae::reconstruction_error(const hal::Image& frame) noexcept {
  const unsigned char* pixels[] = {frame.pixels.data()};
  network_.load_images(pixels);
  if (sampling_) fill_standard_normal({network_.noise(), kLatentSize}, rng_);
  network_.forward(params_.data(), sampling_);
  // CHW -> HWC, so that e_t is the detector's own definition on the camera's layout.
  const float* chw = network_.reconstruction();
  constexpr std::size_t plane = kImageSize * kImageSize;
  for (std::size_t p = 0; p < plane; ++p)
    for (std::size_t c = 0; c < kImageChannels; ++c) reconstruction_hwc_[p * kImageChannels + c] = chw[c * plane + p];
  return detection::reconstruction_error(frame.pixels, reconstruction_hwc_);
}

}  // namespace erm::vae
