#pragma once
// Colours of the nominal world, and the rule that keeps them apart from the obstacles'.
// The nine scenarios use green, red, blue and orange objects; nothing in the nominal world may
// look like them, so a saturated colour in those hue ranges is "obstacle-like" and forbidden.

#include <cstdint>

#include "hal/types/image.hpp"

namespace erm::sim {

using hal::Rgb;

struct Hsv {
  double hue_deg = 0.0;     // [0, 360); 0 for greys
  double saturation = 0.0;  // [0, 1]
  double value = 0.0;       // [0, 1]
};

Hsv to_hsv(Rgb colour) noexcept;

// Saturation above 0.5 with a hue that reads as red (< 15 or >= 340 deg), orange (15-45),
// green (75-165) or blue (195-260). Yellows, cyans, purples and everything muted are allowed.
bool is_obstacle_like(Rgb colour) noexcept;

}  // namespace erm::sim
