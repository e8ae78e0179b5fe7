// The camera renderer: determinism, the golden frame, what the picture shows where, pinhole
// scaling, supersampling against shimmer, that the ego car stays out of view, and the
// frame-detail reference (box_blur_3x3_error) on hand-worked frames.

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "hal/types/image.hpp"
#include "sim/render/camera.hpp"
#include "sim/render/frame_detail.hpp"
#include "sim/render/frame_png.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/vehicle/vehicle_params.hpp"
#include "sim/world/town_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using erm::hal::Image;
using namespace erm::sim;

const TownMap& town() {
  static const TownMap map;
  return map;
}

// A sun high in the south-west behind the camera at location A (the road runs east there).
Lighting test_lighting() { return make_lighting(45.0, 200.0, 1.0, 0.0); }

// Location A's forward lane, `back_m` before it: a straight running east.
Pose2 pose_before_a(double back_m) {
  const double s = town().location('A')->s_m - back_m;
  return town().road().lane_pose(s, Lane::forward);
}

CameraConfig quiet_camera(int supersampling = 3) {
  CameraConfig c;
  c.noise_sigma = 0.0;
  c.supersampling = supersampling;
  return c;
}

Image render(Renderer& renderer, const Pose2& pose,
             std::span<const ObstaclePrimitive> obstacle = {}, std::uint64_t seed = 7,
             std::uint32_t frame = 0) {
  Image image;
  renderer.render(town(), obstacle, pose, test_lighting(), seed, frame, image);
  return image;
}

double mean_abs_difference(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    sum += std::abs(int{a.pixels[i]} - int{b.pixels[i]});
  return sum / static_cast<double>(a.pixels.size());
}

std::uint64_t fnv1a(const Image& image) {
  std::uint64_t h = 0xCBF2'9CE4'8422'2325ULL;
  for (const std::uint8_t v : image.pixels) {
    h ^= v;
    h *= 0x0000'0100'0000'01B3ULL;
  }
  return h;
}

// A green box standing on the lane centre with its near face `distance_m` ahead of the camera.
ObstaclePrimitive green_box_ahead(const Pose2& pose, const CameraConfig& camera,
                                  double distance_m) {
  ObstaclePrimitive p;
  p.shape = ObstaclePrimitive::Shape::box;
  p.box = {{pose.to_world({camera.mount_x_m + distance_m + 2.25, 0.0}), 2.25, 0.9, pose.yaw_rad},
           0.0,
           1.45};
  p.rgb = {40, 170, 50};
  return p;
}

// Per image row, how many pixels' worth of the green box the frame shows against the same
// frame without it (fractional: each pixel's change in green excess over the box's full
// excess), and the column centroid; the widest row is the box's rear face.
struct GreenRow {
  double width_px = 0.0;
  double centroid_col = 0.0;
};
double green_excess(const Image& image, std::size_t r, std::size_t c) {
  return image.at(r, c, 1) - 0.5 * (image.at(r, c, 0) + image.at(r, c, 2));
}
GreenRow widest_green_row(const Image& with, const Image& without, double full_excess) {
  GreenRow best;
  for (std::size_t r = 0; r < erm::hal::kImageHeight; ++r) {
    double width = 0.0, moment = 0.0;
    for (std::size_t c = 0; c < erm::hal::kImageWidth; ++c) {
      const double change = green_excess(with, r, c) - green_excess(without, r, c);
      const double w = std::clamp(change / full_excess, 0.0, 1.0);
      width += w;
      moment += w * (static_cast<double>(c) + 0.5);
    }
    if (width > best.width_px) best = {width, moment / width};
  }
  return best;
}

}  // namespace

TEST_CASE("camera configuration: defaults are valid, bad fields are named", "[render]") {
  CHECK(std::string(validate(CameraConfig{})).empty());
  auto message = [](auto change) {
    CameraConfig c;
    change(c);
    return std::string(validate(c));
  };
  CHECK(message([](CameraConfig& c) { c.horizontal_fov_deg = 170.0; }).find("horizontal_fov_deg") !=
        std::string::npos);
  CHECK(message([](CameraConfig& c) { c.mount_z_m = 0.0; }).find("mount_z_m") != std::string::npos);
  CHECK(message([](CameraConfig& c) { c.pitch_deg = -45.0; }).find("pitch_deg") !=
        std::string::npos);
  CHECK(message([](CameraConfig& c) { c.supersampling = 0; }).find("supersampling") !=
        std::string::npos);
  CHECK(message([](CameraConfig& c) { c.noise_sigma = -1.0; }).find("noise_sigma") !=
        std::string::npos);
  CHECK(message([](CameraConfig& c) { c.fade_start_m = 90.0; }).find("fade_start_m") !=
        std::string::npos);
}

TEST_CASE("no part of the ego car is visible: the bottom row sees the road beyond the bumper",
          "[render]") {
  const VehicleParams car;
  const double front_bumper_m = car.length_m - car.rear_overhang_m;  // ahead of the rear axle
  const CameraConfig camera;
  const CameraFrame frame = camera_frame(camera, {});  // rear axle at the origin, facing +x
  for (int col = 0; col <= 64; col += 4) {
    const Ray3 ray = camera_ray(frame, col, 64.0);  // the lowest edge of the image
    REQUIRE(ray.direction.z < 0.0);
    const double ground_x = ray.origin.x + (-ray.origin.z / ray.direction.z) * ray.direction.x;
    CHECK(ground_x > front_bumper_m + 0.5);
  }
  // The camera sits above the roof (a sedan is ~1.45 m tall), so no ray can meet the body on
  // the way down either.
  CHECK(camera.mount_z_m > 1.6);
}

TEST_CASE("same inputs give byte-identical frames; another frame index changes only the noise",
          "[render]") {
  CameraConfig camera;
  camera.noise_sigma = 2.0;
  Renderer renderer(camera);
  const Pose2 pose = pose_before_a(40.0);
  const Image a = render(renderer, pose, {}, 11, 5);
  const Image b = render(renderer, pose, {}, 11, 5);
  CHECK(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size()) == 0);

  const Image c = render(renderer, pose, {}, 11, 6);
  const double diff = mean_abs_difference(a, c);
  CHECK(diff > 0.5);  // the noise did change
  // Two independent noises of sigma 2: |difference| averages 2 * sqrt(2) * sqrt(2 / pi) = 2.3.
  CHECK(diff < 3.5);
}

TEST_CASE("golden frame: location A's lane, 40 m before it, no noise", "[render]") {
  Renderer renderer(quiet_camera());
  const Image image = render(renderer, pose_before_a(40.0));
  // Regenerate after an intended change to the renderer, camera or map: run this test, copy the
  // "actual" value it reports, and look at the frame first (to_rgb_image + write_png). The value
  // is per platform if libm's sin/cos/exp/sqrt round differently there (glibc x86-64 here).
  CHECK(fnv1a(image) == 0x2AE8'B4EE'C1AF'2B15ULL);
}

TEST_CASE("geometry: road below, sky above, an obstacle centred and shrinking with distance",
          "[render]") {
  const CameraConfig camera = quiet_camera(4);
  Renderer renderer(camera);
  const Pose2 pose = pose_before_a(40.0);
  const Image empty = render(renderer, pose);

  // Bottom rows, middle columns: asphalt (72, 72, 75) lit by the 45 deg sun (~0.98).
  for (std::size_t r = 56; r < 64; ++r) {
    for (std::size_t c = 26; c < 38; ++c) {
      INFO("row " << r << " col " << c);
      CHECK(std::abs(int{empty.at(r, c, 0)} - 70) <= 8);
      CHECK(std::abs(int{empty.at(r, c, 0)} - int{empty.at(r, c, 2)}) <= 6);
    }
  }
  // Top rows, middle columns: sky, bright and bluish.
  for (std::size_t r = 0; r < 4; ++r) {
    for (std::size_t c = 24; c < 40; ++c) {
      INFO("row " << r << " col " << c);
      CHECK(empty.at(r, c, 2) > 150);
      CHECK(empty.at(r, c, 2) > empty.at(r, c, 0));
    }
  }

  // Pinhole: a 1.8 m wide face at distance d spans 1.8 / d * f pixels, f = 32 / tan(45 deg).
  const ObstaclePrimitive near_box[] = {green_box_ahead(pose, camera, 10.0)};
  const ObstaclePrimitive far_box[] = {green_box_ahead(pose, camera, 20.0)};
  const Image near_image = render(renderer, pose, near_box);
  const Image far_image = render(renderer, pose, far_box);
  // The face's full excess: the greenest pixel of the near frame, which it surely covers.
  double full = 0.0;
  for (std::size_t r = 0; r < erm::hal::kImageHeight; ++r) {
    for (std::size_t c = 0; c < erm::hal::kImageWidth; ++c)
      full = std::max(full, green_excess(near_image, r, c));
  }
  REQUIRE(full > 80.0);  // a strongly green face is in view
  const GreenRow near_row = widest_green_row(near_image, empty, full);
  const GreenRow far_row = widest_green_row(far_image, empty, full);
  CHECK(near_row.centroid_col == Approx(32.0).margin(0.5));
  CHECK(far_row.centroid_col == Approx(32.0).margin(0.5));
  // Within 10% of 5.76 and 2.88 px, and of the 2:1 ratio (4 x 4 samples: coverage to ~1/16 px).
  CHECK(near_row.width_px == Approx(5.76).epsilon(0.1));
  CHECK(far_row.width_px == Approx(2.88).epsilon(0.1));
  CHECK(near_row.width_px / far_row.width_px == Approx(2.0).epsilon(0.1));
}

TEST_CASE("the field of view is configurable: a narrower one magnifies by the tangent ratio",
          "[render]") {
  const Pose2 pose = pose_before_a(40.0);
  auto face_width_px = [&](double fov_deg) {
    CameraConfig camera = quiet_camera(4);
    camera.horizontal_fov_deg = fov_deg;
    Renderer renderer(camera);
    const ObstaclePrimitive box[] = {green_box_ahead(pose, camera, 20.0)};
    const Image with = render(renderer, pose, box), without = render(renderer, pose);
    double full = 0.0;
    for (std::size_t r = 0; r < erm::hal::kImageHeight; ++r) {
      for (std::size_t c = 0; c < erm::hal::kImageWidth; ++c)
        full = std::max(full, green_excess(with, r, c));
    }
    return widest_green_row(with, without, full).width_px;
  };
  // 1.8 m at 20 m: 1.8 / 20 * 32 / tan(fov / 2) pixels.
  const double wide = face_width_px(90.0), narrow = face_width_px(60.0);
  CHECK(wide == Approx(2.88).epsilon(0.1));
  CHECK(narrow == Approx(2.88 * std::sqrt(3.0)).epsilon(0.1));  // tan 45 / tan 30
}

// Shimmer is flicker: a pixel jumping as an edge crosses it. The mean |frame-to-frame
// difference| cannot show it: an edge sweeping over a pixel changes it by the same total
// whether in one jump (one sample) or in nine steps of a ninth (3 x 3), and at 0.05 m per frame
// the edges move a few hundredths of a pixel, so both give ~0.1 grey levels here. The RMS
// difference weighs the jumps: one jump of c gives c^2, nine steps (c/9)^2 each give c^2 / 9.
TEST_CASE("supersampling reduces shimmer when the car creeps forward", "[render]") {
  auto rms_change = [](int supersampling) {
    Renderer renderer(quiet_camera(supersampling));
    Image previous = render(renderer, pose_before_a(40.0));
    constexpr int kFrames = 40;
    double sum = 0.0;
    for (int k = 1; k <= kFrames; ++k) {
      const Image next = render(renderer, pose_before_a(40.0 - 0.05 * k));
      for (std::size_t i = 0; i < erm::hal::kImageValues; ++i) {
        const double d = int{next.pixels[i]} - int{previous.pixels[i]};
        sum += d * d;
      }
      previous = next;
    }
    return std::sqrt(sum / (kFrames * static_cast<double>(erm::hal::kImageValues)));
  };
  const double single = rms_change(1), supersampled = rms_change(3);
  INFO("RMS frame-to-frame change: 1 sample " << single << ", 3 x 3 " << supersampled);
  CHECK(supersampled < 0.5 * single);  // measured 2.2 and 0.8 grey levels
}

TEST_CASE("culling keeps a short list, and rendering allocates nothing", "[render]") {
  Renderer renderer(quiet_camera());
  Image image;
  const Pose2 pose = pose_before_a(40.0);
  renderer.render(town(), {}, pose, test_lighting(), 1, 0, image);
  const std::size_t all =
      town().buildings().size() + town().poles().size() + 2 * town().trees().size();
  CHECK(renderer.candidate_count() > 0);
  CHECK(renderer.candidate_count() < all / 4);

  erm::test::AllocationScope scope;
  renderer.render(town(), {}, pose, test_lighting(), 1, 1, image);
  CHECK(scope.allocations() == 0);
}

TEST_CASE("to_rgb_image copies the frame", "[render]") {
  Image frame;
  frame.at(3, 5, 1) = 200;
  const erm::cli::RgbImage image = to_rgb_image(frame);
  CHECK(image.width == 64);
  CHECK(image.height == 64);
  CHECK(image.at(5, 3).g == 200);
}

// box_blur_3x3_error: each case worked by hand; per channel a lone 255 spreads as 255/9 per
// window it falls into, and at the corner edge replication counts it 4, 2, 2 and 1 times.
TEST_CASE("box_blur_3x3_error: flat, a lone pixel inside, a lone pixel in the corner") {
  const double values = 255.0 * 255.0;  // e_t's unit: each value on [0, 1], summed
  Image frame;
  frame.pixels.fill(137);
  CHECK(box_blur_3x3_error(frame) == 0.0);

  frame.pixels.fill(0);
  for (std::size_t ch = 0; ch < 3; ++ch) frame.at(20, 30, ch) = 255;
  // The pixel itself keeps 255 - 255/9; its eight neighbours get 255/9.
  const double inside = 3.0 * 255.0 * 255.0 * (64.0 / 81.0 + 8.0 / 81.0) / values;  // 8/3
  CHECK(box_blur_3x3_error(frame) == Approx(inside).epsilon(1e-12));

  frame.pixels.fill(0);
  for (std::size_t ch = 0; ch < 3; ++ch) frame.at(0, 0, ch) = 255;
  // (0,0) blurs to 4*255/9, (0,1) and (1,0) to 2*255/9, (1,1) to 255/9.
  const double corner = 3.0 * 255.0 * 255.0 * (25.0 + 4.0 + 4.0 + 1.0) / 81.0 / values;
  CHECK(box_blur_3x3_error(frame) == Approx(corner).epsilon(1e-12));
}
