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
// than what it already hit (a ground ray that lands before the nearest one tests none); a ray
// skips a candidate outside its bearing interval after two comparisons. The candidates are
// also binned by image column (kColumnBins slices): each candidate's bearing interval maps to
// the columns it can appear in (widened by a hundredth of a pixel), and a ray walks only the
// list of its own column's slice, still in distance order. The slice comes from the ray's image
// column, not from its direction, so the lists can be loaded before the ray is computed
// (binning by the ray's bearing was slower: a division on the way to the first test). A
// candidate left out of a slice could not pass the bearing test there, so no pixel changes.
//
// Supersampling is adaptive, to meet the time budget: one pass traces the 65 x 65 pixel corners
// and notes what each hit (sky, a ground band, which object); a pixel whose four corners hit the
// same surface is their average, and only a pixel with an edge inside it gets the full
// supersampling^2 rays (averaged with its corners). (A feature thinner than a pixel that falls
// between all four corners, e.g. a far lamp post, can be missed; supersampling = 1 is plain one ray
// per pixel centre.)
//
// Per-ray costs, for the 0.5 ms budget (issue 4; ~10,000 rays a frame, ~40% of them edge
// supersamples): the ground band comes from the map's ground grid (TownMap::ground_kind_at,
// inline for most points, see sim/world/ground_grid.hpp), and the lit colour of each band is
// worked out once per frame (the ground is flat); the haze transmission exp(k d) is a per-frame
// table of whole metres times a 5-term Taylor series for the rest (relative error < 2e-10,
// far below a grey level); one reciprocal of the ray's vertical component serves the ground
// and every candidate, and the slab and cylinder tests multiply by reciprocals; a hit's normal
// is worked out for the nearest hit only; trace() is inlined into its callers. Checked against
// the renderer before these changes (December 2026): 400 nominal frames round the whole loop
// (with and without noise, haze 0-0.2), the nine scenarios at three seeds and two distances,
// the contact sheet and a 200-frame dataset all came out byte-identical.
//
// Deterministic: the same inputs give byte-identical frames. The noise comes from one SplitMix64
// stream per (noise_seed, frame_index), consumed in pixel order. render() allocates nothing;
// all buffers are sized at construction.

#include <array>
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

  static constexpr std::size_t kColumnBins = 16;
  // The slice of an image column in [0, 64] (clamped; NaN gives 0).
  static std::size_t column_bin(double col) noexcept;

  void gather(const TownMap& map, std::span<const ObstaclePrimitive> obstacle,
              const CameraFrame& frame) noexcept;
  void bin_candidates() noexcept;
  void offer(const Candidate& candidate, const CameraFrame& frame) noexcept;
  // `col` is the image column the ray passes through (its slice's candidates are tested).
  Sample trace(const TownMap& map, const Ray3& ray, const Shade& shade,
               double col) const noexcept;
  Vec3 pixel(const TownMap& map, const CameraFrame& frame, const Shade& shade, std::size_t row,
             std::size_t col) const noexcept;

  CameraConfig config_;
  double view_tan_ = 1.0;  // tangent of the widest horizontal ray angle in the xy plane
  // A ray through image point (u, v) (image-plane units, see camera_ray) has bearing
  // u / (cos(pitch) - v sin(pitch)); the divisor's range over the image:
  double bearing_divisor_lo_ = 1.0, bearing_divisor_hi_ = 1.0;
  double tan_half_fov_ = 1.0;
  std::vector<Vec2> sample_offsets_;  // within a pixel, [0, 1)^2
  std::vector<Sample> corners_;       // (64 + 1)^2, row-major
  std::vector<ObjectRef> refs_;
  std::vector<Candidate> candidates_;
  std::size_t candidate_count_ = 0;
  // Slice b lists bin_members_[b * candidates_.size() ..] (bin_counts_[b] indices into
  // candidates_, nearest first).
  std::vector<std::uint16_t> bin_members_;
  std::array<std::size_t, kColumnBins> bin_counts_{};
  std::vector<double> haze_table_;  // see Shade::transmission
};

}  // namespace erm::sim
