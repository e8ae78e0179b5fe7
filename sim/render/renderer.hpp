#pragma once
// The camera renderer: casts supersampled rays from the ego car's camera into the town and the
// obstacle and writes the 64 x 64 x 3 frame. Per sample the nearest of the ground (the plane
// z = 0; kerb and sidewalk take their colour from ground_at but their 0.15 m height is
// ignored, invisible at this resolution), buildings, poles, trees and obstacle parts is shaded
// (Lambert with the sun, plus ambient), hazed and faded into the horizon with distance; rays
// that hit nothing show a sky gradient. No shadows.
//
// Culling: once per frame, the objects near the view (from the map's grid index) and the
// obstacle's parts are filtered to those inside the horizontal view wedge and within
// max_distance_m, prepared for fast tests (box trig precomputed) and sorted by a lower bound on
// their distance, so each ray stops testing as soon as the next candidate cannot be nearer
// than what it already hit; a ray skips a candidate outside its bearing interval after two
// comparisons.
//
// Supersampling is adaptive, to meet the time budget: one pass traces the 65 x 65 pixel corners
// and notes what each hit (sky, a ground band, which object); a pixel whose four corners hit the
// same surface is their average, and only a pixel with an edge inside it gets the full
// supersampling^2 rays (averaged with its corners). (A feature thinner than a pixel that falls
// between all four corners, e.g. a far lamp post, can be missed; supersampling = 1 is plain one ray
// per pixel centre.)
//
// Deterministic: the same inputs give byte-identical frames. The noise comes from one SplitMix64
// stream per (noise_seed, frame_index), consumed in pixel order. render() allocates nothing;
// all buffers are sized at construction.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/types/image.hpp"
#include "sim/render/camera.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/primitive.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {

class Renderer {
 public:
  // Precondition: validate(config) is "" (checked by the caller, who reports the message).
  explicit Renderer(const CameraConfig& config);

  const CameraConfig& config() const noexcept { return config_; }

  // Writes out.pixels and sets out.sequence = frame_index; out.timestamp is the caller's.
  void render(const TownMap& map, std::span<const ObstaclePrimitive> obstacle,
              const Pose2& vehicle_rear_axle_pose, const Lighting& lighting,
              std::uint64_t noise_seed, std::uint32_t frame_index, hal::Image& out) noexcept;

  // How many primitives the last frame tested after culling (for tests and benchmarks).
  std::size_t candidate_count() const noexcept { return candidate_count_; }

 private:
  struct Candidate {
    bool is_box = true;
    Vec2 centre;
    double cos_yaw = 1.0, sin_yaw = 0.0;  // box
    double half_x = 0.0, half_y = 0.0;    // box half extents, or the cylinder radius in half_x
    double z_min = 0.0, z_max = 0.0;
    Vec3 colour;          // base colour, 0-255
    double near_m = 0.0;  // lower bound on the distance from the camera to any of its points
    // The bearings it covers seen from the camera, as tangents of the angle to the right of the
    // view direction in the ground plane: a ray outside [bearing_lo, bearing_hi] cannot hit it.
    double bearing_lo = 0.0, bearing_hi = 0.0;
  };
  struct Shade;  // the frame's lighting, prepared once
  struct Sample {
    Vec3 colour;
    std::uint32_t surface = 0;  // 0 sky or beyond max distance, 1 + GroundKind, or 16 + candidate
  };

  void gather(const TownMap& map, std::span<const ObstaclePrimitive> obstacle,
              const CameraFrame& frame) noexcept;
  void offer(const Candidate& candidate, const CameraFrame& frame) noexcept;
  Sample trace(const TownMap& map, const Ray3& ray, const Shade& shade) const noexcept;
  Vec3 pixel(const TownMap& map, const CameraFrame& frame, const Shade& shade, std::size_t row,
             std::size_t col) const noexcept;

  CameraConfig config_;
  double view_tan_ = 1.0;             // tangent of the widest horizontal ray angle in the xy plane
  std::vector<Vec2> sample_offsets_;  // within a pixel, [0, 1)^2
  std::vector<Sample> corners_;       // (64 + 1)^2, row-major
  std::vector<ObjectRef> refs_;
  std::vector<Candidate> candidates_;
  std::size_t candidate_count_ = 0;
};

}  // namespace erm::sim
