#pragma once
// The ego car's forward-facing pinhole camera: where it sits on the car, where it looks, how
// wide it sees, and how the renderer samples each of the 64 x 64 pixels.

#include <cmath>
#include <cstdint>

#include "hal/types/image.hpp"
#include "sim/geometry/pose.hpp"
#include "sim/geometry/ray.hpp"

namespace erm::sim {

struct CameraConfig {
  // 90 degrees horizontal: CARLA's camera default, the simulator the paper's VAE was trained
  // in, so a 64 x 64 frame covers the same road width. Square pixels, so 90 deg vertically too.
  double horizontal_fov_deg = 90.0;
  // Mount relative to the rear-axle pose (x forward, y left, z up from the ground). CARLA's
  // usual RGB mount is 1.5 m ahead of the car's centre and 2.4 m up; with our 2.8 m wheelbase
  // that is 2.9 m ahead of the rear axle. It has to be this high: with a 90 deg square view the
  // lowest ray points 50 deg down, and from a windscreen mount (1.6 m, 1.4 m) it would land on
  // the bonnet; from here it meets the road ~2 m ahead, 1.2 m beyond the front bumper (3.7 m).
  double mount_x_m = 2.9;
  double mount_y_m = 0.0;
  double mount_z_m = 2.4;
  // Slightly down, so the road fills the lower half and the horizon sits just above the middle.
  double pitch_deg = -5.0;
  // Samples per pixel = supersampling^2, on a rotated ("n-rooks") grid: every one of the
  // N^2 sub-columns and sub-rows holds exactly one sample, which smooths near-horizontal and
  // near-vertical edges (lane markings, walls) better than a square N x N grid.
  int supersampling = 3;
  // Sensor noise, Gaussian-like, in grey levels (0-255), per channel and pixel. 0 = none.
  double noise_sigma = 2.0;
  // Objects beyond this are not tested; the scene fades into the horizon colour from
  // fade_start_m to max_distance_m so nothing pops in as the car approaches.
  double max_distance_m = 80.0;
  // A study only (erm-sim experiment --camera-without-poles): false leaves the lamp posts out of
  // the frame, to measure what they do to the VAE's error; the car still collides with them.
  bool draw_poles = true;
  double fade_start_m = 60.0;
};

// "" when usable, otherwise a one-line message naming the first bad field.
const char* validate(const CameraConfig& config) noexcept;

// The camera's position and unit axes in the world for one vehicle pose.
struct CameraFrame {
  Vec3 origin;
  Vec3 forward;
  Vec3 right;
  Vec3 up;
  double tan_half_fov = 1.0;  // image-plane half-width at unit distance (width = height)
};

CameraFrame camera_frame(const CameraConfig& config, const Pose2& rear_axle_pose) noexcept;

// The unit ray through image point (col, row), in pixels from the top-left corner of the image:
// (0, 0) is that corner, (32, 32) the image centre, (64, 64) the bottom-right corner. Inline:
// the renderer calls it for every ray (~10,000 a frame).
inline Ray3 camera_ray(const CameraFrame& f, double col, double row) noexcept {
  constexpr double kHalfW = 0.5 * static_cast<double>(hal::kImageWidth);
  constexpr double kHalfH = 0.5 * static_cast<double>(hal::kImageHeight);
  const double u = (col - kHalfW) / kHalfW * f.tan_half_fov;
  const double v = (kHalfH - row) / kHalfW * f.tan_half_fov;  // square pixels
  const Vec3 a = f.forward + u * f.right + v * f.up;          // never zero: forward is a unit vector
  return {f.origin, (1.0 / std::sqrt(dot(a, a))) * a};
}

}  // namespace erm::sim
