#include "sim/render/renderer.hpp"

#include <algorithm>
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
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) sum += static_cast<double>((bits >> (16 * k)) & 0xFFFFu);
  constexpr double kScale = 1.7320508075688772 / 65536.0;  // sqrt(12 / 4) per unit of 2^16
  return (sum - 2.0 * 65535.0) * kScale;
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
  double fade_start_m = 0.0, fade_inv_m = 0.0, max_distance_m = 0.0;

  Vec3 lit(Vec3 base, Vec3 normal) const noexcept {
    return base * (brightness * (ambient + sun_strength * std::max(0.0, dot(normal, sun))));
  }
  // Haze (Beer-Lambert over the path) and then the fade into the horizon near max distance.
  Vec3 through_air(Vec3 colour, double d) const noexcept {
    if (haze_per_m != 0.0) colour = lerp(horizon, colour, std::exp(haze_per_m * d));
    if (d > fade_start_m)
      colour = lerp(colour, horizon, std::min(1.0, (d - fade_start_m) * fade_inv_m));
    return colour;
  }
  Vec3 sky(double dz) const noexcept {
    return lerp(horizon, zenith, std::clamp(dz / 0.6, 0.0, 1.0));
  }
};

Renderer::Renderer(const CameraConfig& config)
    : config_(config),
      sample_offsets_(sample_pattern(config.supersampling)),
      corners_((hal::kImageHeight + 1) * (hal::kImageWidth + 1)),
      refs_(kMaxObjectRefs),
      candidates_(2 * kMaxObjectRefs + kMaxObstaclePrimitives) {
  // The widest ray in the ground plane leaves through an image corner (see camera_ray); the
  // bottom corners are the widest when the camera pitches down, the top ones when it pitches up.
  const CameraFrame f = camera_frame(config_, {});
  for (const double row : {0.0, static_cast<double>(hal::kImageHeight)}) {
    const Vec3 d = camera_ray(f, 0.0, row).direction;
    view_tan_ = std::max(view_tan_, std::abs(d.y) / d.x);
  }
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
    return Candidate{false,     c.centre,  1.0,    0.0, c.radius_m, 0.0,
                     c.z_min_m, c.z_max_m, colour, 0.0, 0.0,        0.0};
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
}

Renderer::Sample Renderer::trace(const TownMap& map, const Ray3& ray,
                                 const Shade& shade) const noexcept {
  const Vec3 o = ray.origin, d = ray.direction;
  double best = shade.max_distance_m;
  Vec3 normal;
  const Candidate* hit = nullptr;
  const double ground_t = d.z < 0.0 ? -o.z / d.z : kInf;
  best = std::min(best, ground_t);
  const double bearing = dot(d, shade.right) / (d.x * shade.heading.x + d.y * shade.heading.y);

  for (std::size_t i = 0; i < candidate_count_; ++i) {
    const Candidate& c = candidates_[i];
    if (c.near_m >= best) break;  // sorted: nothing further on can be nearer
    if (bearing < c.bearing_lo || bearing > c.bearing_hi) continue;
    const double px = o.x - c.centre.x, py = o.y - c.centre.y;
    // Interval of t inside the vertical extent, then inside the footprint; the entry is the
    // later of the two entries. The camera is never inside an object, so entry > 0 is a hit.
    double z_in = -kInf, z_out = kInf;
    if (d.z != 0.0) {
      const double a = (c.z_min - o.z) / d.z, b = (c.z_max - o.z) / d.z;
      z_in = std::min(a, b);
      z_out = std::max(a, b);
    } else if (o.z < c.z_min || o.z > c.z_max) {
      continue;
    }
    if (z_out <= 0.0 || z_in >= best) continue;
    double in = z_in, out = z_out;
    Vec3 n{0.0, 0.0, d.z < 0.0 ? 1.0 : -1.0};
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
        const double a = (-ext[axis] - lo[axis]) / ld[axis], b = (ext[axis] - lo[axis]) / ld[axis];
        const double enter = std::min(a, b);
        out = std::min(out, std::max(a, b));
        if (enter > in) {
          in = enter;
          const double s = ld[axis] < 0.0 ? 1.0 : -1.0;  // the face faces against the ray
          n = axis == 0 ? Vec3{s * c.cos_yaw, s * c.sin_yaw, 0.0}
                        : Vec3{-s * c.sin_yaw, s * c.cos_yaw, 0.0};
        }
      }
    } else {
      const double r = c.half_x, a = d.x * d.x + d.y * d.y;
      if (a == 0.0) {
        if (px * px + py * py > r * r) continue;
      } else {
        const double b = px * d.x + py * d.y, disc = b * b - a * (px * px + py * py - r * r);
        if (disc < 0.0) continue;
        const double root = std::sqrt(disc);
        const double enter = (-b - root) / a;
        out = std::min(out, (-b + root) / a);
        if (enter > in) {
          in = enter;
          n = Vec3{(px + enter * d.x) / r, (py + enter * d.y) / r, 0.0};
        }
      }
    }
    if (in > 0.0 && in < out && in < best) {
      best = in;
      normal = n;
      hit = &c;
    }
  }

  if (hit != nullptr) {
    return {shade.through_air(shade.lit(hit->colour, normal), best),
            16u + static_cast<std::uint32_t>(hit - candidates_.data())};
  }
  if (best == ground_t) {
    const Vec3 p = o + best * d;
    const GroundSample g = map.ground_at({p.x, p.y});
    return {shade.through_air(
                shade.lit(to_vec(g.colour.r, g.colour.g, g.colour.b), {0.0, 0.0, 1.0}), best),
            1u + static_cast<std::uint32_t>(g.kind)};
  }
  return {d.z < 0.0 ? shade.horizon : shade.sky(d.z), 0u};
}

Vec3 Renderer::pixel(const TownMap& map, const CameraFrame& frame, const Shade& shade,
                     std::size_t row, std::size_t col) const noexcept {
  const double x = static_cast<double>(col), y = static_cast<double>(row);
  if (sample_offsets_.size() == 1)
    return trace(map, camera_ray(frame, x + 0.5, y + 0.5), shade).colour;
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
    sum += trace(map, camera_ray(frame, x + s.x, y + s.y), shade).colour;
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
  shade.fade_start_m = config_.fade_start_m;
  shade.fade_inv_m = 1.0 / (config_.max_distance_m - config_.fade_start_m);
  shade.max_distance_m = config_.max_distance_m;

  // One stream per (seed, frame): the frame index is folded in through a SplitMix64 step so
  // neighbouring frames get unrelated noise.
  base::SplitMix64 rng(
      base::SplitMix64(noise_seed ^ (0xD1B5'4A32'D192'ED03ULL * (frame_index + 1ULL))).next());
  if (sample_offsets_.size() > 1) {
    std::size_t i = 0;
    for (std::size_t row = 0; row <= hal::kImageHeight; ++row) {
      for (std::size_t col = 0; col <= hal::kImageWidth; ++col) {
        corners_[i++] = trace(
            map, camera_ray(frame, static_cast<double>(col), static_cast<double>(row)), shade);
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
