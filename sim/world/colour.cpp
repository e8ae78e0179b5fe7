#include "sim/world/colour.hpp"

#include <algorithm>

namespace erm::sim {

Hsv to_hsv(Rgb colour) noexcept {
  const double r = colour.r / 255.0, g = colour.g / 255.0, b = colour.b / 255.0;
  const double max = std::max({r, g, b}), min = std::min({r, g, b});
  const double chroma = max - min;
  Hsv hsv{0.0, max > 0.0 ? chroma / max : 0.0, max};
  if (chroma <= 0.0) return hsv;
  double hue = 0.0;
  if (max == r) {
    hue = (g - b) / chroma;
  } else if (max == g) {
    hue = (b - r) / chroma + 2.0;
  } else {
    hue = (r - g) / chroma + 4.0;
  }
  hue *= 60.0;
  hsv.hue_deg = hue < 0.0 ? hue + 360.0 : hue;
  return hsv;
}

bool is_obstacle_like(Rgb colour) noexcept {
  const Hsv hsv = to_hsv(colour);
  if (hsv.saturation <= 0.5) return false;
  const double h = hsv.hue_deg;
  const bool red = h < 15.0 || h >= 340.0;
  const bool orange = h >= 15.0 && h < 45.0;
  const bool green = h >= 75.0 && h < 165.0;
  const bool blue = h >= 195.0 && h < 260.0;
  return red || orange || green || blue;
}

}  // namespace erm::sim
