#include "sim/render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "hal/base/split_mix.hpp"

namespace erm::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Room for every object near the view; the town has ~270 in all.
constexpr std::size_t kMaxObjectRefs = 1024;
constexpr std::size_t kMaxObstaclePrimitives = 64;

// Sky at nominal brightness: pale at the horizon, deeper blue overhead.
constexpr Vec3 kSkyHorizon{205.0, 212.0, 222.0};
constexpr Vec3 kSkyZenith{100.0, 145.0, 205.0};

Vec3 to_vec(std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept {
  return {static_cast<double>(r), static_cast<double>(g), static_cast<double>(b)};
}

Vec3 lerp(Vec3 a, Vec3 b, double w) noexcept { return a + w * (b - a); }

std::uint8_t quantise(double v) noexcept {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0) + 0.5);
}

// Sum of four uniforms from the 16-bit quarters of one draw, centred and scaled to unit
// variance (Irwin-Hall): Gaussian enough for sensor noise, and no libm, so it is the same on
// every platform.
double unit_noise(base::SplitMix64& rng) noexcept {
  const std::uint64_t bits = rng.next();
  // Summed as integers (exact, as the sum of the same values as doubles would be), converted once.
  std::int64_t sum = 0;
  for (int k = 0; k < 4; ++k) sum += static_cast<std::int64_t>((bits >> (16 * k)) & 0xFFFFu);
  constexpr double kScale = 1.7320508075688772 / 65536.0;  // sqrt(12 / 4) per unit of 2^16
  return static_cast<double>(sum - 2 * 65535) * kScale;
}

// Rotated-grid ("n-rooks") offsets: sample (i, j) of an n x n grid sits in sub-column
// i*n + j and sub-row j*n + i of the n^2 x n^2 subdivision, so no two share a column or row.
std::vector<Vec2> sample_pattern(int n) {
  std::vector<Vec2> offsets;
  const double cells = static_cast<double>(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      offsets.push_back({(static_cast<double>(i * n + j) + 0.5) / cells,
                         (static_cast<double>(j * n + i) + 0.5) / cells});
    }
  }
  return offsets;
}

}  // namespace

struct Renderer::Shade {
  Vec2 heading;  // of the camera in the ground plane, unit
  Vec3 right;    // the camera's right axis (horizontal)
  Vec3 sun;
  double ambient = 0.0, sun_strength = 0.0, brightness = 1.0;
  Vec3 horizon, zenith;
  double haze_per_m = 0.0;  // ln(1 - haze) / 100: transmission exp(haze_per_m * d)
  // exp(haze_per_m * i) for whole metres i = 0 .. max distance, filled per frame when hazy.
  const double* haze_per_whole_m = nullptr;
  double fade_start_m = 0.0, fade_inv_m = 0.0, max_distance_m = 0.0;

  Vec3 lit(Vec3 base, Vec3 normal) const noexcept {
    return base * (brightness * (ambient + sun_strength * std::max(0.0, dot(normal, sun))));
  }
  // Haze (Beer-Lambert over the path) and then the fade into the horizon near max distance.
  Vec3 through_air(Vec3 colour, double d) const noexcept {
    if (haze_per_m != 0.0) colour = lerp(horizon, colour, transmission(d));
    if (d > fade_start_m)
      colour = lerp(colour, horizon, std::min(1.0, (d - fade_start_m) * fade_inv_m));
    return colour;
  }
  // exp(haze_per_m * d) for 0 <= d <= max_distance_m: the whole metres from the table, the
  // rest (an exponent in (haze_per_m, 0], above -0.07 for any haze up to 0.999) by its Taylor
  // series to the 5th power, relative error below 2e-10 -- a libm exp per ray was 6% of a frame.
  double transmission(double d) const noexcept {
    const auto whole = static_cast<std::size_t>(d);  // d >= 0: truncation is floor
    const double y = haze_per_m * (d - static_cast<double>(whole));
    // Horner with the Taylor coefficients 1/k! as constants (a division per term cost more than
    // the libm exp it replaces).
    constexpr double c2 = 1.0 / 2.0, c3 = 1.0 / 6.0, c4 = 1.0 / 24.0, c5 = 1.0 / 120.0;
    const double rest = 1.0 + y * (1.0 + y * (c2 + y * (c3 + y * (c4 + y * c5))));
    return haze_per_whole_m[whole] * rest;
  }
  // The ground is flat, so each band's lit colour is one value per frame.
  std::array<Vec3, 6> ground{};

  Vec3 sky(double dz) const noexcept {
    return lerp(horizon, zenith, std::clamp(dz / 0.6, 0.0, 1.0));
  }
};

Renderer::Renderer(const CameraConfig& config)
    : config_(config),
      sample_offsets_(sample_pattern(config.supersampling)),
      corners_((hal::kImageHeight + 1) * (hal::kImageWidth + 1)),
      refs_(kMaxObjectRefs),
      candidates_(2 * kMaxObjectRefs + kMaxObstaclePrimitives),
      bin_members_(kColumnBins * candidates_.size()),
      // Whole metres 0 .. max distance (rays end there at the latest), and one beyond.
      haze_table_(static_cast<std::size_t>(config.max_distance_m) + 2) {
  static_assert(2 * kMaxObjectRefs + kMaxObstaclePrimitives <= 0xFFFF, "slice lists are 16-bit");
  // The widest ray in the ground plane leaves through an image corner (see camera_ray); the
  // bottom corners are the widest when the camera pitches down, the top ones when it pitches up.
  const CameraFrame f = camera_frame(config_, {});
  for (const double row : {0.0, static_cast<double>(hal::kImageHeight)}) {
    const Vec3 d = camera_ray(f, 0.0, row).direction;
    view_tan_ = std::max(view_tan_, std::abs(d.y) / d.x);
  }
  // The divisor is linear in v, so its extremes are at the top and bottom edges (v = +-tan);
  // validate() keeps it positive (|pitch| + half the field of view < 85 deg).
  tan_half_fov_ = f.tan_half_fov;
  const double pitch_rad = config_.pitch_deg * std::numbers::pi / 180.0;
  const double top = std::cos(pitch_rad) - tan_half_fov_ * std::sin(pitch_rad);
  const double bottom = std::cos(pitch_rad) + tan_half_fov_ * std::sin(pitch_rad);
  bearing_divisor_lo_ = std::min(top, bottom);
  bearing_divisor_hi_ = std::max(top, bottom);
}

void Renderer::offer(const Candidate& c, const CameraFrame& frame) noexcept {
  if (candidate_count_ == candidates_.size()) return;
  const double radius = c.is_box ? std::hypot(c.half_x, c.half_y) : c.half_x;
  const Vec2 p = c.centre - xy(frame.origin);
  const Vec2 h = normalised(xy(frame.forward));
  const double ahead = dot(p, h), side = std::abs(cross(h, p));
  const double dist = norm(p);
  if (ahead < -radius || dist - radius > config_.max_distance_m) return;
  // Distance outside the wedge's edge line (direction (1, view_tan)) must not exceed the radius.
  if ((side - ahead * view_tan_) > radius * std::sqrt(1.0 + view_tan_ * view_tan_)) return;
  // Bearing interval of the bounding circle, clamped to the half-plane ahead (every ray's
  // bearing lies within +-90 deg, see validate).
  constexpr double kQuarter = 0.5 * std::numbers::pi;
  const double bearing = std::atan2(dot(p, xy(frame.right)), ahead);
  const double half = dist > radius ? std::asin(radius / dist) : kQuarter;
  const double lo = bearing - half, hi = bearing + half;
  if (lo >= kQuarter || hi <= -kQuarter) return;
  Candidate& slot = candidates_[candidate_count_++];
  slot = c;
  slot.near_m = std::max(0.0, dist - radius);
  slot.bearing_lo = lo <= -kQuarter ? -kInf : std::tan(lo);
  slot.bearing_hi = hi >= kQuarter ? kInf : std::tan(hi);
}

void Renderer::gather(const TownMap& map, std::span<const ObstaclePrimitive> obstacle,
                      const CameraFrame& frame) noexcept {
  candidate_count_ = 0;
  const Vec2 h = normalised(xy(frame.forward));
  const double reach = config_.max_distance_m;
  const OrientedBox2 view{xy(frame.origin) + 0.5 * reach * h, 0.5 * reach, reach * view_tan_,
                          std::atan2(h.y, h.x)};
  const std::size_t found = std::min(map.objects_near(view, 1.0, refs_), refs_.size());

  auto box = [](const Box3& b, Vec3 colour) {
    return Candidate{true,
                     b.footprint.centre,
                     std::cos(b.footprint.yaw_rad),
                     std::sin(b.footprint.yaw_rad),
                     b.footprint.half_length_m,
                     b.footprint.half_width_m,
                     b.z_min_m,
                     b.z_max_m,
                     colour,
                     0.0,
                     0.0,
                     0.0};
  };
  auto cylinder = [](const Cylinder3& c, Vec3 colour) {
    return Candidate{false, c.centre, 1.0, 0.0, c.radius_m, 0.0,
                     c.z_min_m, c.z_max_m, colour, 0.0, 0.0, 0.0};
  };
  for (std::size_t i = 0; i < found; ++i) {
    const ObjectRef ref = refs_[i];
    switch (ref.kind) {
      case ObjectKind::building: {
        const Building& b = map.buildings()[ref.index];
        offer(box(b.box, to_vec(b.colour.r, b.colour.g, b.colour.b)), frame);
        break;
      }
      case ObjectKind::pole: {
        if (!config_.draw_poles) break;
        const Pole& p = map.poles()[ref.index];
        offer(cylinder(p.cylinder, to_vec(p.colour.r, p.colour.g, p.colour.b)), frame);
        break;
      }
      case ObjectKind::tree: {
        const Tree& t = map.trees()[ref.index];
        offer(cylinder(t.trunk, to_vec(t.trunk_colour.r, t.trunk_colour.g, t.trunk_colour.b)),
              frame);
        offer(cylinder(t.crown, to_vec(t.crown_colour.r, t.crown_colour.g, t.crown_colour.b)),
              frame);
        break;
      }
    }
  }
  for (const ObstaclePrimitive& p :
       obstacle.first(std::min(obstacle.size(), kMaxObstaclePrimitives))) {
    const Vec3 colour = to_vec(p.rgb[0], p.rgb[1], p.rgb[2]);
    offer(p.shape == ObstaclePrimitive::Shape::box ? box(p.box, colour)
                                                   : cylinder(p.cylinder, colour),
          frame);
  }
  std::sort(candidates_.begin(),
            candidates_.begin() + static_cast<std::ptrdiff_t>(candidate_count_),
            [](const Candidate& a, const Candidate& b) { return a.near_m < b.near_m; });
  bin_candidates();
}

std::size_t Renderer::column_bin(double col) noexcept {
  const double slice =
      col * (static_cast<double>(kColumnBins) / static_cast<double>(hal::kImageWidth));
  if (!(slice > 0.0)) return 0;  // also NaN
  // Positive: truncation is floor.
  return slice >= static_cast<double>(kColumnBins - 1) ? kColumnBins - 1
                                                       : static_cast<std::size_t>(slice);
}

void Renderer::bin_candidates() noexcept {
  bin_counts_.fill(0);
  // Far more than the rounding between a ray's computed bearing and u / divisor (~1e-13 px),
  // far less than a slice.
  constexpr double kSlack_px = 0.01;
  constexpr double kHalfW = 0.5 * static_cast<double>(hal::kImageWidth);
  const std::size_t stride = candidates_.size();
  for (std::size_t i = 0; i < candidate_count_; ++i) {
    const Candidate& c = candidates_[i];
    // u = bearing * divisor; each bound is extreme at one end of the divisor's range.
    const double u_lo = c.bearing_lo == -kInf ? -kInf
                                              : std::min(c.bearing_lo * bearing_divisor_lo_,
                                                         c.bearing_lo * bearing_divisor_hi_);
    const double u_hi = c.bearing_hi == kInf ? kInf
                                             : std::max(c.bearing_hi * bearing_divisor_lo_,
                                                        c.bearing_hi * bearing_divisor_hi_);
    const std::size_t first = column_bin(kHalfW + kHalfW * u_lo / tan_half_fov_ - kSlack_px);
    const std::size_t last = column_bin(kHalfW + kHalfW * u_hi / tan_half_fov_ + kSlack_px);
    for (std::size_t b = first; b <= last; ++b) {
      bin_members_[b * stride + bin_counts_[b]++] = static_cast<std::uint16_t>(i);
    }
  }
}

// Inlined into its three callers: the call and the 32-byte Sample returned through memory cost
// more than the code size, at ~10,000 rays a frame.
[[gnu::always_inline]] inline Renderer::Sample Renderer::trace(const TownMap& map, const Ray3& ray,
                                                               const Shade& shade,
                                                               double col) const noexcept {
  const Vec3 o = ray.origin, d = ray.direction;
  double best = shade.max_distance_m;
  const Candidate* hit = nullptr;
  // The face of a box or cylinder a ray enters by (box faces in the box frame).
  enum class Face : std::uint8_t { cap,
                                   plus_x,
                                   minus_x,
                                   plus_y,
                                   minus_y,
                                   side };
  Face hit_face = Face::cap;
  // One reciprocal per ray serves the ground and every candidate's vertical extent (divisions
  // are the slowest arithmetic here).
  const double inv_dz = d.z != 0.0 ? 1.0 / d.z : 0.0;
  const double ground_t = d.z < 0.0 ? -o.z * inv_dz : kInf;
  best = std::min(best, ground_t);
  const std::size_t bin = column_bin(col);
  const std::uint16_t* members = bin_members_.data() + bin * candidates_.size();
  // Most ground rays end before the nearest candidate: they skip the loop and its division.
  const std::size_t count = bin_counts_[bin] > 0 && candidates_[members[0]].near_m < best
                                ? bin_counts_[bin]
                                : 0;
  const double bearing =
      count > 0 ? dot(d, shade.right) / (d.x * shade.heading.x + d.y * shade.heading.y) : 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const Candidate& c = candidates_[members[k]];
    if (c.near_m >= best) break;  // sorted: nothing further on can be nearer
    if (bearing < c.bearing_lo || bearing > c.bearing_hi) continue;
    const double px = o.x - c.centre.x, py = o.y - c.centre.y;
    // Interval of t inside the vertical extent, then inside the footprint; the entry is the
    // later of the two entries. The camera is never inside an object, so entry > 0 is a hit.
    double z_in = -kInf, z_out = kInf;
    if (d.z != 0.0) {
      const double a = (c.z_min - o.z) * inv_dz, b = (c.z_max - o.z) * inv_dz;
      z_in = std::min(a, b);
      z_out = std::max(a, b);
    } else if (o.z < c.z_min || o.z > c.z_max) {
      continue;
    }
    if (z_out <= 0.0 || z_in >= best) continue;
    double in = z_in, out = z_out;
    // Which face the ray enters by: the normal is worked out for the nearest hit only.
    Face face = Face::cap;
    if (c.is_box) {
      // Slab test in the box frame (rotation by -yaw).
      const double lx = c.cos_yaw * px + c.sin_yaw * py, ly = -c.sin_yaw * px + c.cos_yaw * py;
      const double dx = c.cos_yaw * d.x + c.sin_yaw * d.y, dy = -c.sin_yaw * d.x + c.cos_yaw * d.y;
      const double ext[2] = {c.half_x, c.half_y}, lo[2] = {lx, ly}, ld[2] = {dx, dy};
      for (int axis = 0; axis < 2; ++axis) {
        if (ld[axis] == 0.0) {
          if (std::abs(lo[axis]) > ext[axis]) in = kInf;
          continue;
        }
        const double inv = 1.0 / ld[axis];
        const double a = (-ext[axis] - lo[axis]) * inv, b = (ext[axis] - lo[axis]) * inv;
        const double enter = std::min(a, b);
        out = std::min(out, std::max(a, b));
        if (enter > in) {
          in = enter;
          face = axis == 0 ? (ld[0] < 0.0 ? Face::plus_x : Face::minus_x)
                           : (ld[1] < 0.0 ? Face::plus_y : Face::minus_y);
        }
      }
    } else {
      const double r = c.half_x, a = d.x * d.x + d.y * d.y;
      if (a == 0.0) {
        if (px * px + py * py > r * r) continue;
      } else {
        const double b = px * d.x + py * d.y, disc = b * b - a * (px * px + py * py - r * r);
        if (disc < 0.0) continue;
        const double root = std::sqrt(disc), inv_a = 1.0 / a;
        const double enter = (-b - root) * inv_a;
        out = std::min(out, (-b + root) * inv_a);
        if (enter > in) {
          in = enter;
          face = Face::side;
        }
      }
    }
    if (in > 0.0 && in < out && in < best) {
      best = in;
      hit = &c;
      hit_face = face;
    }
  }

  if (hit != nullptr) {
    const Candidate& c = *hit;
    Vec3 normal{0.0, 0.0, d.z < 0.0 ? 1.0 : -1.0};  // Face::cap
    switch (hit_face) {
      case Face::cap: break;
      case Face::plus_x: normal = {c.cos_yaw, c.sin_yaw, 0.0}; break;
      case Face::minus_x: normal = {-c.cos_yaw, -c.sin_yaw, 0.0}; break;
      case Face::plus_y: normal = {-c.sin_yaw, c.cos_yaw, 0.0}; break;
      case Face::minus_y: normal = {c.sin_yaw, -c.cos_yaw, 0.0}; break;
      case Face::side: {
        const double px = o.x - c.centre.x, py = o.y - c.centre.y, r = c.half_x;
        normal = {(px + best * d.x) / r, (py + best * d.y) / r, 0.0};
        break;
      }
    }
    return {shade.through_air(shade.lit(hit->colour, normal), best),
            16u + static_cast<std::uint32_t>(hit - candidates_.data())};
  }
  if (best == ground_t) {
    const Vec3 p = o + best * d;
    const GroundKind kind = map.ground_kind_at({p.x, p.y});
    return {shade.through_air(shade.ground[static_cast<std::size_t>(kind)], best),
            1u + static_cast<std::uint32_t>(kind)};
  }
  return {d.z < 0.0 ? shade.horizon : shade.sky(d.z), 0u};
}

Vec3 Renderer::pixel(const TownMap& map, const CameraFrame& frame, const Shade& shade,
                     std::size_t row, std::size_t col) const noexcept {
  const double x = static_cast<double>(col), y = static_cast<double>(row);
  if (sample_offsets_.size() == 1)
    return trace(map, camera_ray(frame, x + 0.5, y + 0.5), shade, x + 0.5).colour;
  constexpr std::size_t kStride = hal::kImageWidth + 1;
  const Sample& a = corners_[row * kStride + col];
  const Sample& b = corners_[row * kStride + col + 1];
  const Sample& c = corners_[(row + 1) * kStride + col];
  const Sample& d = corners_[(row + 1) * kStride + col + 1];
  if (a.surface == b.surface && a.surface == c.surface && a.surface == d.surface) {
    return 0.25 * (a.colour + b.colour + c.colour + d.colour);
  }
  // An edge inside: the pattern's rays plus the four corners already traced.
  Vec3 sum = a.colour + b.colour + c.colour + d.colour;
  for (const Vec2 s : sample_offsets_)
    sum += trace(map, camera_ray(frame, x + s.x, y + s.y), shade, x + s.x).colour;
  return (1.0 / static_cast<double>(sample_offsets_.size() + 4)) * sum;
}

void Renderer::render(const TownMap& map, std::span<const ObstaclePrimitive> obstacle,
                      const Pose2& pose, const Lighting& lighting, std::uint64_t noise_seed,
                      std::uint32_t frame_index, hal::Image& out) noexcept {
  const CameraFrame frame = camera_frame(config_, pose);
  gather(map, obstacle, frame);

  Shade shade;
  shade.heading = normalised(xy(frame.forward));
  shade.right = frame.right;
  shade.sun = normalised(lighting.sun_direction);
  shade.ambient = lighting.ambient;
  shade.sun_strength = lighting.sun;
  shade.brightness = lighting.brightness;
  shade.horizon = lighting.brightness * kSkyHorizon;
  shade.zenith = lighting.brightness * kSkyZenith;
  shade.haze_per_m =
      lighting.haze > 0.0 ? std::log1p(-std::min(lighting.haze, 0.999)) / 100.0 : 0.0;
  if (shade.haze_per_m != 0.0) {
    for (std::size_t i = 0; i < haze_table_.size(); ++i)
      haze_table_[i] = std::exp(shade.haze_per_m * static_cast<double>(i));
    shade.haze_per_whole_m = haze_table_.data();
  }
  shade.fade_start_m = config_.fade_start_m;
  shade.fade_inv_m = 1.0 / (config_.max_distance_m - config_.fade_start_m);
  shade.max_distance_m = config_.max_distance_m;
  for (std::size_t k = 0; k < shade.ground.size(); ++k) {
    const Rgb c = ground_sample(static_cast<GroundKind>(k)).colour;
    shade.ground[k] = shade.lit(to_vec(c.r, c.g, c.b), {0.0, 0.0, 1.0});
  }

  // One stream per (seed, frame): the frame index is folded in through a SplitMix64 step so
  // neighbouring frames get unrelated noise.
  base::SplitMix64 rng(
      base::SplitMix64(noise_seed ^ (0xD1B5'4A32'D192'ED03ULL * (frame_index + 1ULL))).next());
  if (sample_offsets_.size() > 1) {
    std::size_t i = 0;
    for (std::size_t row = 0; row <= hal::kImageHeight; ++row) {
      for (std::size_t col = 0; col <= hal::kImageWidth; ++col) {
        const double x = static_cast<double>(col);
        corners_[i++] = trace(map, camera_ray(frame, x, static_cast<double>(row)), shade, x);
      }
    }
  }
  for (std::size_t row = 0; row < hal::kImageHeight; ++row) {
    for (std::size_t col = 0; col < hal::kImageWidth; ++col) {
      const Vec3 c = pixel(map, frame, shade, row, col);
      const double channels[3] = {c.x, c.y, c.z};
      for (std::size_t ch = 0; ch < 3; ++ch) {
        const double noise =
            config_.noise_sigma > 0.0 ? config_.noise_sigma * unit_noise(rng) : 0.0;
        out.at(row, col, ch) = quantise(channels[ch] + noise);
      }
    }
  }
  out.sequence = frame_index;
}

}  // namespace erm::sim
