#include "sim/render/lighting.hpp"

#include <cmath>
#include <numbers>

namespace erm::sim {

Lighting make_lighting(double sun_elevation_deg, double sun_azimuth_deg, double brightness,
                       double haze) noexcept {
  constexpr double kDegToRad = std::numbers::pi / 180.0;
  const double el = sun_elevation_deg * kDegToRad, az = sun_azimuth_deg * kDegToRad;
  Lighting l;
  l.sun_direction = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  l.brightness = brightness;
  l.haze = haze;
  return l;
}

}  // namespace erm::sim
