#pragma once
// The observation-uncertainty measure e_t (METHOD.md section 2): mean squared pixel error over
// every value of the image (12,288 for 64x64x3), on the 0-255 scale of the paper's thresholds.

#include <cstdint>
#include <span>

#include "hal/base/status.hpp"

namespace erm::detection {

// `reconstruction` in [0, 1] as the VAE's sigmoid produces it; it is scaled by 255.
// size_mismatch if the spans differ in length, empty if both are empty, not_finite if the
// reconstruction holds NaN or Inf.
base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const float> reconstruction) noexcept;

// Both images as uint8 (e.g. a quantised decoder's output, or a PNG on disk).
base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const std::uint8_t> reconstruction) noexcept;

}  // namespace erm::detection
