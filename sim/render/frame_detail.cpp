#include "sim/render/frame_detail.hpp"

#include <algorithm>

namespace erm::sim {

double box_blur_3x3_error(const hal::Image& frame) noexcept {
  constexpr int kW = static_cast<int>(hal::kImageWidth), kH = static_cast<int>(hal::kImageHeight);
  double sum_sq = 0.0;
  for (int row = 0; row < kH; ++row) {
    for (int col = 0; col < kW; ++col) {
      for (std::size_t ch = 0; ch < hal::kImageChannels; ++ch) {
        int window = 0;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const auto r = static_cast<std::size_t>(std::clamp(row + dr, 0, kH - 1));
            const auto c = static_cast<std::size_t>(std::clamp(col + dc, 0, kW - 1));
            window += frame.at(r, c, ch);
          }
        }
        const double diff =
            static_cast<double>(frame.at(static_cast<std::size_t>(row), static_cast<std::size_t>(col), ch)) -
            static_cast<double>(window) / 9.0;
        sum_sq += diff * diff;
      }
    }
  }
  return sum_sq / (255.0 * 255.0);  // on [0, 1], summed, as e_t
}

}  // namespace erm::sim
