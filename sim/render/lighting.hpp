#pragma once
// The light of one run: a sun (direction and strength), an ambient term for the shaded sides,
// the overall brightness, and haze. Built from a ScenarioDraw's sun elevation/azimuth,
// brightness and haze.

#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct Lighting {
  Vec3 sun_direction{0.0, 0.0, 1.0};  // unit, from the scene towards the sun
  double brightness = 1.0;            // multiplies all light; 1 = nominal
  double haze = 0.0;                  // fraction of light lost over 100 m (scenario README)
  // A face turned away from the sun gets `ambient`; one facing it squarely ambient + sun.
  // 0.45 + 0.75 sin(45 deg) ~ 1: at a mid-height sun the road shows its base colour.
  double ambient = 0.45;
  double sun = 0.75;
};

// Elevation above the horizon, azimuth counter-clockwise from the map's +x axis (the scenario
// format's conventions).
Lighting make_lighting(double sun_elevation_deg, double sun_azimuth_deg, double brightness,
                       double haze) noexcept;

// The paper suite's one fixed light (METHOD.md section 8, D3; the scenario files in
// sim/scenarios fix their ranges to these): the middle of the drawn ranges.
struct FixedLight {
  static constexpr double sun_elevation_deg = 45.0;
  static constexpr double sun_azimuth_deg = 30.0;
  static constexpr double brightness = 1.0;
  static constexpr double haze = 0.1;
};

}  // namespace erm::sim
