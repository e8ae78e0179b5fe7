#include "algorithms/detection/corridor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace erm::detection {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Where the ray through the centre of pixel (row, col) meets the ground, in the rear axle's
// frame (x ahead, y left); false above the horizon. The same camera model as the simulator's
// renderer (sim/render/camera.hpp): u to the right, v up, on an image plane at unit distance.
bool ground_point(const CameraGeometry& cam, std::size_t row, std::size_t col, double& x, double& y) noexcept {
  constexpr double kHalf = 0.5 * static_cast<double>(hal::kImageWidth);
  const double tan_half = std::tan(0.5 * cam.horizontal_fov_deg * kDegToRad);
  const double u = (static_cast<double>(col) + 0.5 - kHalf) / kHalf * tan_half;
  const double v = (kHalf - (static_cast<double>(row) + 0.5)) / kHalf * tan_half;
  const double c = std::cos(cam.pitch_deg * kDegToRad), s = std::sin(cam.pitch_deg * kDegToRad);
  // forward (c, 0, s), right (0, -1, 0), up = right x forward = (-s, 0, c)
  const double ax = c - v * s, ay = -u, az = s + v * c;
  if (az >= -1e-9) return false;
  const double t = cam.mount_z_m / -az;
  x = cam.mount_x_m + t * ax;
  y = cam.mount_y_m + t * ay;
  return true;
}

// Distance of (x, y) from the arc of curvature k through the origin, heading +x.
double off_path_m(double x, double y, double k) noexcept {
  if (std::abs(k) < 1e-9) return std::abs(y);
  const double r = 1.0 / k;  // the centre is at (0, r): left for k > 0
  return std::abs(std::hypot(x, y - r) - std::abs(r));
}

}  // namespace

const char* validate(const CameraGeometry& c) noexcept {
  if (!(c.horizontal_fov_deg >= 20.0 && c.horizontal_fov_deg <= 120.0)) return "camera.horizontal_fov_deg: must be in [20, 120]";
  if (!(c.mount_z_m > 0.0 && c.mount_z_m <= 5.0)) return "camera.mount_z_m: must be in (0, 5]";
  if (!(std::abs(c.mount_x_m) <= 10.0)) return "camera.mount_x_m: must be in [-10, 10]";
  if (!(std::abs(c.mount_y_m) <= 2.0)) return "camera.mount_y_m: must be in [-2, 2]";
  if (!(c.pitch_deg >= -30.0 && c.pitch_deg <= 30.0)) return "camera.pitch_deg: must be in [-30, 30]";
  return "";
}

const char* validate(const CorridorConfig& c) noexcept {
  if (!(c.half_width_m > 0.0 && c.half_width_m <= 10.0)) return "corridor.half_width_m: must be in (0, 10]";
  if (!(c.max_range_m > 1.0 && c.max_range_m <= 200.0)) return "corridor.max_range_m: must be in (1, 200]";
  if (!(c.max_curvature_per_m >= 0.0 && c.max_curvature_per_m <= 1.0)) return "corridor.max_curvature_per_m: must be in [0, 1]";
  return "";
}

PixelMask corridor_mask(const CameraGeometry& camera, const CorridorConfig& corridor, double k) noexcept {
  PixelMask mask;
  for (std::size_t row = 0; row < hal::kImageHeight; ++row)
    for (std::size_t col = 0; col < hal::kImageWidth; ++col) {
      double x = 0.0, y = 0.0;
      if (!ground_point(camera, row, col, x, y) || x <= 0.0) continue;
      if (std::hypot(x, y) <= corridor.max_range_m && off_path_m(x, y, k) <= corridor.half_width_m) mask.set(row, col);
    }
  return mask;
}

double path_curvature(double yaw_rate_rad_s, double speed_mps, double max_curvature_per_m) noexcept {
  if (!std::isfinite(yaw_rate_rad_s) || !std::isfinite(speed_mps) || speed_mps < 1.0) return 0.0;
  return std::clamp(yaw_rate_rad_s / speed_mps, -max_curvature_per_m, max_curvature_per_m);
}

void CorridorMasks::build(const CameraGeometry& camera, const CorridorConfig& corridor) noexcept {
  corridor_ = corridor;
  constexpr double kHalfBins = static_cast<double>(kBins / 2);
  for (std::size_t b = 0; b < kBins; ++b) {
    const double k = corridor.max_curvature_per_m * (static_cast<double>(b) - kHalfBins) / kHalfBins;
    masks_[b] = corridor_mask(camera, corridor, k);
  }
}

const PixelMask& CorridorMasks::for_curvature(double k) const noexcept {
  constexpr double kHalfBins = static_cast<double>(kBins / 2);
  const double max = corridor_.max_curvature_per_m;
  const double position = max > 0.0 ? std::clamp(k / max, -1.0, 1.0) * kHalfBins + kHalfBins : kHalfBins;
  const double nearest = std::isfinite(position) ? std::round(position) : kHalfBins;
  return masks_[static_cast<std::size_t>(nearest)];
}

}  // namespace erm::detection
