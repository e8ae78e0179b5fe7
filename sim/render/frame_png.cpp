#include "sim/render/frame_png.hpp"

#include <algorithm>

namespace erm::sim {

cli::RgbImage to_rgb_image(const hal::Image& frame) {
  cli::RgbImage image(static_cast<int>(hal::kImageWidth), static_cast<int>(hal::kImageHeight));
  std::copy(frame.pixels.begin(), frame.pixels.end(), image.pixels.begin());
  return image;
}

}  // namespace erm::sim
