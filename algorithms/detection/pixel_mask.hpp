#pragma once
// A set of the camera frame's 64 x 64 pixels, e.g. the drivable corridor ahead (corridor.hpp):
// e_t over those pixels only (region_reconstruction_error). 512 bytes, no heap.

#include <bitset>
#include <cstddef>

#include "hal/types/image.hpp"

namespace erm::detection {

class PixelMask {
 public:
  static constexpr std::size_t kPixels = hal::kImageWidth * hal::kImageHeight;

  // Unchecked (operator[], not bitset's throwing set/test: the firmware has no exceptions);
  // callers index inside the frame.
  void set(std::size_t row, std::size_t col) noexcept { bits_[row * hal::kImageWidth + col] = true; }
  bool test(std::size_t row, std::size_t col) const noexcept { return bits_[row * hal::kImageWidth + col]; }
  bool test(std::size_t pixel) const noexcept { return bits_[pixel]; }  // pixel = row * width + col
  std::size_t count() const noexcept { return bits_.count(); }
  void clear() noexcept { bits_.reset(); }

 private:
  std::bitset<kPixels> bits_;
};

}  // namespace erm::detection
