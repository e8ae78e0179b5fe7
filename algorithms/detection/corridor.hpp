#pragma once
// The drivable corridor ahead (issue 28): the pixels whose ray meets the ground within
// half_width_m of the path the car is on -- an arc of its current curvature, from the rear
// axle -- and at most max_range_m from it. An obstacle on the road stands in the corridor (the
// rays through it, continued, meet the ground behind it in the lane); a lamp post at the kerb,
// 2.5 m from the lane's centre, does not. e_t over the corridor (region_reconstruction_error)
// therefore ignores what the kerbside does, which is where the paper's rule finds most of its
// false alarms.
//
// The camera's geometry is the vehicle's (the simulator's CameraConfig defaults: CARLA's 90 deg
// camera, 2.9 m ahead of the rear axle, 2.4 m up, pitched 5 deg down). Masks for a fixed set of
// curvatures are built once at configuration (CorridorMasks); the tick picks the nearest.

#include <array>
#include <cstddef>

#include "algorithms/detection/pixel_mask.hpp"

namespace erm::detection {

struct CameraGeometry {
  double horizontal_fov_deg = 90.0;  // square pixels: the vertical field of view is the same
  double mount_x_m = 2.9;            // ahead of the rear axle
  double mount_y_m = 0.0;            // left of the centre line
  double mount_z_m = 2.4;            // above the ground
  double pitch_deg = -5.0;           // negative: down
};

struct CorridorConfig {
  double half_width_m = 1.75;        // a lane: 3.5 m
  double max_range_m = 40.0;         // from the rear axle; beyond it the road is a few pixels
  double max_curvature_per_m = 0.1;  // the tightest bend the bank covers (10 m radius)
};

// "" if usable, else one line naming the field.
const char* validate(const CameraGeometry& camera) noexcept;
const char* validate(const CorridorConfig& corridor) noexcept;

// The corridor for one curvature (1/m, positive: turning left, as a positive yaw rate).
PixelMask corridor_mask(const CameraGeometry& camera, const CorridorConfig& corridor, double curvature_per_m) noexcept;

// The path's curvature from the vehicle's motion: yaw rate / speed, clamped to the bank's range;
// 0 below 1 m/s (standing or creeping, the ratio means nothing) or when either is not finite.
double path_curvature(double yaw_rate_rad_s, double speed_mps, double max_curvature_per_m) noexcept;

// Masks for kBins curvatures evenly spaced over [-max, +max] (0 among them), built once.
class CorridorMasks {
 public:
  static constexpr std::size_t kBins = 21;

  void build(const CameraGeometry& camera, const CorridorConfig& corridor) noexcept;
  // The mask of the bin nearest to `curvature_per_m` (clamped to the range).
  const PixelMask& for_curvature(double curvature_per_m) const noexcept;
  const CorridorConfig& config() const noexcept { return corridor_; }

 private:
  CorridorConfig corridor_{};
  std::array<PixelMask, kBins> masks_{};
};

}  // namespace erm::detection
