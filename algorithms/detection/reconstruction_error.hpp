#pragma once
// The observation-uncertainty measure e_t (METHOD.md sections 2 and 8, D1): the VAE's summed
// squared error over every value of the image (12,288 for 64x64x3), each value on [0, 1] -- the
// reconstruction loss term of the paper's VAE code, and the unit of its thresholds (ULe 29-38).

#include <cstdint>
#include <span>

#include "algorithms/detection/pixel_mask.hpp"
#include "hal/base/status.hpp"

namespace erm::detection {

// e_t of a 64x64x3 image lies in [0, kMaxReconstructionError]: every value off by the full range.
inline constexpr double kMaxReconstructionError = 12288.0;
// The first campaign's unit, the mean squared error on the 0-255 scale, per unit of e_t:
// mse_255 = e_t x 65025 / 12288. Only for comparing with that campaign's numbers.
inline constexpr double kMse255PerErrorUnit = 65025.0 / 12288.0;

// `reconstruction` in [0, 1] as the VAE's sigmoid produces it; `input` is scaled by 1/255.
// size_mismatch if the spans differ in length, empty if both are empty, not_finite if the
// reconstruction holds NaN or Inf.
base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const float> reconstruction) noexcept;

// Both images as uint8 (e.g. a quantised decoder's output, or a PNG on disk), both scaled by 1/255.
base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const std::uint8_t> reconstruction) noexcept;

// e_t over the pixels of `region` only (all three channels of each): the same unit, a subset of
// the sum. Both images are HWC 64 x 64 x 3 (size_mismatch otherwise); 0 for an empty region.
base::Result<double> region_reconstruction_error(std::span<const std::uint8_t> input,
                                                 std::span<const std::uint8_t> reconstruction,
                                                 const PixelMask& region) noexcept;
base::Result<double> region_reconstruction_error(std::span<const std::uint8_t> input,
                                                 std::span<const float> reconstruction,
                                                 const PixelMask& region) noexcept;

}  // namespace erm::detection
