// The corridor ahead (algorithms/detection/corridor.hpp), the region error and the nominal
// baseline. The corridor's geometry is checked against the simulator's own camera
// (sim/render/camera.hpp: the rays the renderer casts), an independent implementation.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "algorithms/detection/corridor.hpp"
#include "algorithms/detection/nominal_baseline.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "sim/render/camera.hpp"

using erm::base::Status;
using erm::detection::CameraGeometry;
using erm::detection::CorridorConfig;
using erm::detection::CorridorMasks;
using erm::detection::NominalBaseline;
using erm::detection::PixelMask;

namespace {

// The renderer's ray through the centre of pixel (row, col), met with the ground plane, in the
// rear axle's frame; false above the horizon.
bool renderer_ground_point(std::size_t row, std::size_t col, double& x, double& y) {
  const erm::sim::CameraConfig camera;
  const auto frame = erm::sim::camera_frame(camera, erm::sim::Pose2{});
  const auto ray = erm::sim::camera_ray(frame, static_cast<double>(col) + 0.5, static_cast<double>(row) + 0.5);
  if (ray.direction.z >= 0.0) return false;
  const double t = -ray.origin.z / ray.direction.z;
  x = ray.origin.x + t * ray.direction.x;
  y = ray.origin.y + t * ray.direction.y;
  return true;
}

double off_arc(double x, double y, double k) {
  if (k == 0.0) return std::abs(y);
  const double r = 1.0 / k;
  return std::abs(std::hypot(x, y - r) - std::abs(r));
}

}  // namespace

TEST_CASE("corridor: every pixel agrees with the renderer's rays, straight and curved") {
  const CameraGeometry camera;  // the simulator's CameraConfig defaults
  const CorridorConfig corridor;
  for (const double k : {0.0, 0.03, -0.03, 0.1}) {
    const PixelMask mask = erm::detection::corridor_mask(camera, corridor, k);
    std::size_t inside = 0, borderline = 0;
    for (std::size_t row = 0; row < 64; ++row)
      for (std::size_t col = 0; col < 64; ++col) {
        double x = 0.0, y = 0.0;
        const bool ground = renderer_ground_point(row, col, x, y);
        const bool expected = ground && x > 0.0 && std::hypot(x, y) <= corridor.max_range_m && off_arc(x, y, k) <= corridor.half_width_m;
        const bool near_edge = ground && (std::abs(off_arc(x, y, k) - corridor.half_width_m) < 1e-6 ||
                                          std::abs(std::hypot(x, y) - corridor.max_range_m) < 1e-6);
        CAPTURE(k, row, col, x, y);
        if (near_edge) ++borderline;
        else REQUIRE(mask.test(row, col) == expected);
        inside += expected ? 1 : 0;
      }
    REQUIRE(borderline == 0);
    REQUIRE(mask.count() == inside);
    REQUIRE(inside > 300);  // the lower half's road: hundreds of pixels
  }
}

TEST_CASE("corridor: the bottom centre pixel is the road 5 m ahead, worked by hand") {
  // Row 63's centre: 31.5 px below the middle of 32 px = tan(45 deg): 44.55 deg below the
  // optical axis, 49.55 deg below the horizon; 2.4 m up: 2.4 / tan(49.55 deg) = 2.046 m ahead
  // of the camera, 2.9 + 2.046 = 4.95 m ahead of the rear axle.
  const double below = std::atan(31.5 / 32.0) + 5.0 * std::numbers::pi / 180.0;
  const double x = 2.9 + 2.4 / std::tan(below);
  REQUIRE(x == Approx(4.946).margin(0.01));
  const PixelMask mask = erm::detection::corridor_mask({}, {}, 0.0);
  REQUIRE(mask.test(63, 31));
  REQUIRE(mask.test(63, 32));
  // The bottom corners meet the ground about 2.2 m from the centre line: outside.
  REQUIRE_FALSE(mask.test(63, 0));
  REQUIRE_FALSE(mask.test(63, 63));
  // Above the horizon nothing.
  for (std::size_t col = 0; col < 64; ++col) REQUIRE_FALSE(mask.test(0, col));
}

TEST_CASE("corridor: a lamp post at the kerb stays out, an obstacle in the lane is in") {
  const PixelMask mask = erm::detection::corridor_mask({}, {}, 0.0);
  // Pixels whose ray meets the ground 2.55 m right of the centre line (a post's foot; its
  // body's rays meet the ground even farther out) are never in the corridor.
  std::size_t post_pixels = 0;
  for (std::size_t row = 0; row < 64; ++row)
    for (std::size_t col = 0; col < 64; ++col) {
      double x = 0.0, y = 0.0;
      if (!renderer_ground_point(row, col, x, y) || x < 2.0 || x > 10.0 || std::abs(y + 2.55) > 0.2) continue;
      ++post_pixels;
      REQUIRE_FALSE(mask.test(row, col));
    }
  REQUIRE(post_pixels > 0);
  // A 1.5 m tall obstacle on the centre line 10 m ahead: the ray through its top, continued,
  // meets the ground 2.4 / 0.9 x (10 - 2.9) + 2.9 = 21.8 m ahead, inside the 40 m reach.
  const double tan_top = 0.9 / (10.0 - 2.9);                                       // rises 0.9 m below the camera over 7.1 m
  const double v = std::tan(std::atan(tan_top) - 5.0 * std::numbers::pi / 180.0);  // from the optical axis, downwards
  const auto row = static_cast<std::size_t>(32.0 + 32.0 * v);
  REQUIRE(mask.test(row, 32));
}

TEST_CASE("corridor: the bank picks the nearest curvature; the path's curvature from yaw rate and speed") {
  CorridorMasks bank;
  bank.build({}, {});
  const CorridorConfig c;
  REQUIRE(&bank.for_curvature(0.0) == &bank.for_curvature(0.004));  // bins are 0.01 apart
  REQUIRE(&bank.for_curvature(0.0) != &bank.for_curvature(0.006));
  REQUIRE(&bank.for_curvature(0.5) == &bank.for_curvature(0.1));  // clamped
  REQUIRE(&bank.for_curvature(std::nan("")) == &bank.for_curvature(0.0));
  // The same masks as built one at a time.
  const PixelMask left = erm::detection::corridor_mask({}, c, 0.05);
  REQUIRE(bank.for_curvature(0.05).count() == left.count());
  // Turning left moves the corridor left in the image: more of it in the left half.
  auto left_half = [](const PixelMask& m) {
    std::size_t n = 0;
    for (std::size_t row = 0; row < 64; ++row)
      for (std::size_t col = 0; col < 32; ++col) n += m.test(row, col) ? 1 : 0;
    return n;
  };
  const PixelMask straight = erm::detection::corridor_mask({}, c, 0.0);
  REQUIRE(left_half(left) > left_half(straight));
  REQUIRE(left_half(erm::detection::corridor_mask({}, c, -0.05)) < left_half(straight));

  REQUIRE(erm::detection::path_curvature(0.2, 5.0, 0.1) == Approx(0.04));
  REQUIRE(erm::detection::path_curvature(-0.2, 5.0, 0.1) == Approx(-0.04));
  REQUIRE(erm::detection::path_curvature(2.0, 5.0, 0.1) == 0.1);
  REQUIRE(erm::detection::path_curvature(0.2, 0.5, 0.1) == 0.0);  // creeping: no curvature
  REQUIRE(erm::detection::path_curvature(std::nan(""), 5.0, 0.1) == 0.0);
}

TEST_CASE("corridor configuration is validated") {
  CameraGeometry camera;
  REQUIRE(*erm::detection::validate(camera) == '\0');
  camera.mount_z_m = 0.0;
  REQUIRE(std::string(erm::detection::validate(camera)).find("camera.mount_z_m") == 0);
  CorridorConfig corridor;
  corridor.half_width_m = -1.0;
  REQUIRE(std::string(erm::detection::validate(corridor)).find("corridor.half_width_m") == 0);
  corridor = {};
  corridor.max_range_m = 0.5;
  REQUIRE(std::string(erm::detection::validate(corridor)).find("corridor.max_range_m") == 0);
}

TEST_CASE("region error: the masked pixels' summed squared error, worked by hand") {
  std::vector<std::uint8_t> input(12288, 100), recon8(12288, 100);
  std::vector<float> reconf(12288, 100.0f / 255.0f);
  PixelMask mask;
  mask.set(10, 20);  // pixel 10 * 64 + 20 = 660: values 1980..1982
  mask.set(63, 63);  // the last pixel: values 12285..12287
  // In the mask: channel diffs of 255, 0, 51 (pixel 660) and 0, 0, 255 (pixel 4095).
  input[1980] = 255;
  recon8[1980] = 0;
  reconf[1980] = 0.0f;
  input[1982] = 151;
  input[12287] = 0;
  recon8[12287] = 255;
  reconf[12287] = 1.0f;
  input[5000] = 255;  // outside the mask: not counted
  recon8[1982] = 100;
  const double expected = (255.0 * 255 + 51.0 * 51 + 255.0 * 255) / (255.0 * 255);
  REQUIRE(erm::detection::region_reconstruction_error(input, recon8, mask).value() == Approx(expected).epsilon(1e-12));
  REQUIRE(erm::detection::region_reconstruction_error(input, reconf, mask).value() == Approx(expected).epsilon(1e-6));
  REQUIRE(erm::detection::region_reconstruction_error(input, recon8, PixelMask{}).value() == 0.0);
  // The whole mask is the whole frame's e_t.
  PixelMask all;
  for (std::size_t r = 0; r < 64; ++r)
    for (std::size_t c = 0; c < 64; ++c) all.set(r, c);
  REQUIRE(erm::detection::region_reconstruction_error(input, recon8, all).value() ==
          erm::detection::reconstruction_error(input, recon8).value());
  REQUIRE(erm::detection::region_reconstruction_error(std::span(input).first(100), recon8, mask).status() == Status::size_mismatch);
}

TEST_CASE("nominal baseline: residuals per place, worked by hand") {
  NominalBaseline b;
  REQUIRE(b.residual(10.0, 0.0).status() == Status::not_ready);
  const std::vector<double> centre{10.0, 20.0, 30.0}, spread{1.0, 2.0, 5.0};
  REQUIRE(b.configure(100.0, 1.0, centre, spread) == Status::ok);
  REQUIRE(b.residual(12.0, 100.5).value() == Approx(2.0));   // bin 0: (12 - 10) / 1
  REQUIRE(b.residual(16.0, 101.0).value() == Approx(-2.0));  // bin 1: (16 - 20) / 2
  REQUIRE(b.residual(40.0, 102.9).value() == Approx(2.0));   // bin 2
  REQUIRE(b.bin_at(50.0) == 0);                              // before the table: its first bin
  REQUIRE(b.bin_at(500.0) == 2);                             // after it: its last
  REQUIRE(b.residual(std::nan(""), 100.0).status() == Status::not_finite);
  // On a loop of 1000 m a table from s = 999 wraps: s = 0.5 is 1.5 m into it.
  REQUIRE(b.configure(999.0, 1.0, centre, spread, 1000.0) == Status::ok);
  REQUIRE(b.bin_at(0.5) == 1);
  REQUIRE(b.bin_at(998.5) == 0);  // just before the start, not a lap later
  // Bad tables change nothing.
  const std::vector<double> bad_spread{1.0, 0.0, 1.0}, short_spread{1.0};
  REQUIRE(b.configure(0.0, 1.0, centre, bad_spread) == Status::invalid_argument);
  REQUIRE(b.configure(0.0, 1.0, centre, short_spread) == Status::invalid_argument);
  REQUIRE(b.configure(0.0, 0.0, centre, spread) == Status::invalid_argument);
  REQUIRE(b.bins() == 3);
  REQUIRE(b.bin_at(0.5) == 1);
}
