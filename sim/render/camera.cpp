#include "sim/render/camera.hpp"

#include <cmath>
#include <numbers>

#include "hal/types/image.hpp"

namespace erm::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

const char* validate(const CameraConfig& c) noexcept {
  if (!(c.horizontal_fov_deg >= 20.0 && c.horizontal_fov_deg <= 120.0)) {
    return "camera.horizontal_fov_deg: must be in [20, 120]";
  }
  if (!(c.mount_z_m > 0.0 && c.mount_z_m <= 5.0)) return "camera.mount_z_m: must be in (0, 5]";
  if (!(std::abs(c.mount_x_m) <= 10.0)) return "camera.mount_x_m: must be in [-10, 10]";
  if (!(std::abs(c.mount_y_m) <= 2.0)) return "camera.mount_y_m: must be in [-2, 2]";
  if (!(c.pitch_deg >= -30.0 && c.pitch_deg <= 30.0))
    return "camera.pitch_deg: must be in [-30, 30]";
  // Every ray must point forward in the ground plane, which the renderer's culling relies on.
  if (std::abs(c.pitch_deg) + 0.5 * c.horizontal_fov_deg >= 85.0) {
    return "camera.pitch_deg: |pitch| + half the field of view must stay below 85 deg";
  }
  if (c.supersampling < 1 || c.supersampling > 8) return "camera.supersampling: must be in [1, 8]";
  if (!(c.noise_sigma >= 0.0 && c.noise_sigma <= 50.0))
    return "camera.noise_sigma: must be in [0, 50]";
  if (!(c.max_distance_m > 1.0 && c.max_distance_m <= 500.0)) {
    return "camera.max_distance_m: must be in (1, 500]";
  }
  if (!(c.fade_start_m >= 0.0 && c.fade_start_m < c.max_distance_m)) {
    return "camera.fade_start_m: must be in [0, max_distance_m)";
  }
  return "";
}

CameraFrame camera_frame(const CameraConfig& config, const Pose2& pose) noexcept {
  const Vec2 mount = pose.to_world({config.mount_x_m, config.mount_y_m});
  const double pitch = config.pitch_deg * kDegToRad;
  const Vec2 h = pose.heading();
  CameraFrame f;
  f.origin = {mount.x, mount.y, config.mount_z_m};
  f.forward = {h.x * std::cos(pitch), h.y * std::cos(pitch), std::sin(pitch)};
  f.right = {h.y, -h.x, 0.0};
  f.up = cross(f.right, f.forward);
  f.tan_half_fov = std::tan(0.5 * config.horizontal_fov_deg * kDegToRad);
  return f;
}

}  // namespace erm::sim
