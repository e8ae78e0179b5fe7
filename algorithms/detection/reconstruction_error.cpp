#include "algorithms/detection/reconstruction_error.hpp"

#include <cmath>

namespace erm::detection {

base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const float> reconstruction) noexcept {
  if (input.size() != reconstruction.size()) return base::Status::size_mismatch;
  if (input.empty()) return base::Status::empty;
  double sum = 0.0;
  for (std::size_t k = 0; k < input.size(); ++k) {
    const double diff = static_cast<double>(input[k]) - 255.0 * static_cast<double>(reconstruction[k]);
    sum += diff * diff;
  }
  const double error = sum / (255.0 * 255.0);
  if (!std::isfinite(error)) return base::Status::not_finite;
  return error;
}

base::Result<double> reconstruction_error(std::span<const std::uint8_t> input,
                                          std::span<const std::uint8_t> reconstruction) noexcept {
  if (input.size() != reconstruction.size()) return base::Status::size_mismatch;
  if (input.empty()) return base::Status::empty;
  // The sum is exact in integers (12,288 * 255^2 fits easily in 64 bits); one rounding at the end.
  std::uint64_t sum = 0;
  for (std::size_t k = 0; k < input.size(); ++k) {
    const int diff = int{input[k]} - int{reconstruction[k]};
    sum += static_cast<std::uint64_t>(diff * diff);
  }
  return static_cast<double>(sum) / (255.0 * 255.0);
}

base::Result<double> region_reconstruction_error(std::span<const std::uint8_t> input,
                                                 std::span<const std::uint8_t> reconstruction,
                                                 const PixelMask& region) noexcept {
  if (input.size() != hal::kImageValues || reconstruction.size() != hal::kImageValues) return base::Status::size_mismatch;
  std::uint64_t sum = 0;  // exact in integers, as the whole frame's
  for (std::size_t p = 0; p < PixelMask::kPixels; ++p) {
    if (!region.test(p)) continue;
    for (std::size_t c = 0; c < hal::kImageChannels; ++c) {
      const std::size_t k = p * hal::kImageChannels + c;
      const int diff = int{input[k]} - int{reconstruction[k]};
      sum += static_cast<std::uint64_t>(diff * diff);
    }
  }
  return static_cast<double>(sum) / (255.0 * 255.0);
}

base::Result<double> region_reconstruction_error(std::span<const std::uint8_t> input,
                                                 std::span<const float> reconstruction,
                                                 const PixelMask& region) noexcept {
  if (input.size() != hal::kImageValues || reconstruction.size() != hal::kImageValues) return base::Status::size_mismatch;
  double sum = 0.0;
  for (std::size_t p = 0; p < PixelMask::kPixels; ++p) {
    if (!region.test(p)) continue;
    for (std::size_t c = 0; c < hal::kImageChannels; ++c) {
      const std::size_t k = p * hal::kImageChannels + c;
      const double diff = static_cast<double>(input[k]) - 255.0 * static_cast<double>(reconstruction[k]);
      sum += diff * diff;
    }
  }
  const double error = sum / (255.0 * 255.0);
  if (!std::isfinite(error)) return base::Status::not_finite;
  return error;
}

}  // namespace erm::detection
