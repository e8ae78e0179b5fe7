#pragma once
// One camera frame as the VAE sees it: 64 x 64 RGB, 8 bits per channel, row-major HWC
// (value index = (row * width + col) * channels + channel), as the paper's 64x64x3 input.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/types/time.hpp"

namespace erm::hal {

inline constexpr std::size_t kImageWidth = 64;
inline constexpr std::size_t kImageHeight = 64;
inline constexpr std::size_t kImageChannels = 3;
inline constexpr std::size_t kImageValues = kImageWidth * kImageHeight * kImageChannels;  // 12,288

// One pixel's colour, 8 bits per channel: the camera's, the simulated world's and the host
// tools' pictures' (the project's one colour type).
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(Rgb, Rgb) noexcept = default;
};

struct Image {
  std::array<std::uint8_t, kImageValues> pixels{};
  std::uint32_t sequence = 0;  // frame counter of the source; gaps mean dropped frames
  TimePoint timestamp{};       // exposure time on the monotonic time line

  static constexpr std::size_t index(std::size_t row, std::size_t col, std::size_t channel) noexcept {
    return (row * kImageWidth + col) * kImageChannels + channel;
  }
  std::uint8_t& at(std::size_t row, std::size_t col, std::size_t channel) noexcept {
    return pixels[index(row, col, channel)];
  }
  std::uint8_t at(std::size_t row, std::size_t col, std::size_t channel) const noexcept {
    return pixels[index(row, col, channel)];
  }
};

}  // namespace erm::hal
