#include "sim/geometry/ray.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace erm::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Keeps the nearest candidate hit at t > 0.
struct Nearest {
  double t = kInf;
  Vec3 normal;
  void offer(double candidate_t, Vec3 candidate_normal) noexcept {
    if (candidate_t > 0.0 && candidate_t < t) {
      t = candidate_t;
      normal = candidate_normal;
    }
  }
  std::optional<RayHit> result() const noexcept {
    if (t == kInf) return std::nullopt;
    return RayHit{t, normal};
  }
};

// One slab of the slab method: narrows [t_near, t_far] to where the ray is between lo and hi
// along one axis, remembering the normal of the face crossed at each end.
struct Slabs {
  double t_near = -kInf, t_far = kInf;
  Vec3 n_near, n_far;
  bool empty = false;

  void clip(double origin, double direction, double lo, double hi, Vec3 axis) noexcept {
    if (direction == 0.0) {
      if (origin < lo || origin > hi) empty = true;  // parallel to and outside the slab
      return;
    }
    double t_lo = (lo - origin) / direction, t_hi = (hi - origin) / direction;
    // Entering through lo means the outward normal there is -axis; through hi, +axis.
    Vec3 n_enter = -axis, n_exit = axis;
    if (t_lo > t_hi) {
      std::swap(t_lo, t_hi);
      std::swap(n_enter, n_exit);
    }
    if (t_lo > t_near) {
      t_near = t_lo;
      n_near = n_enter;
    }
    if (t_hi < t_far) {
      t_far = t_hi;
      n_far = n_exit;
    }
  }
};

}  // namespace

std::optional<RayHit> intersect_ground(const Ray3& ray) noexcept {
  if (ray.direction.z == 0.0) return std::nullopt;
  const double t = -ray.origin.z / ray.direction.z;
  if (!(t > 0.0)) return std::nullopt;
  return RayHit{t, {0.0, 0.0, ray.origin.z >= 0.0 ? 1.0 : -1.0}};
}

std::optional<RayHit> intersect(const Ray3& ray, const Box3& box) noexcept {
  const Pose2 frame = box.footprint.frame();
  const Vec2 o = frame.to_local(xy(ray.origin));
  const Vec2 d = frame.direction_to_local(xy(ray.direction));
  const double hl = box.footprint.half_length_m, hw = box.footprint.half_width_m;

  Slabs s;
  s.clip(o.x, d.x, -hl, hl, {1.0, 0.0, 0.0});
  s.clip(o.y, d.y, -hw, hw, {0.0, 1.0, 0.0});
  s.clip(ray.origin.z, ray.direction.z, box.z_min_m, box.z_max_m, {0.0, 0.0, 1.0});
  if (s.empty || s.t_near > s.t_far || s.t_far <= 0.0) return std::nullopt;

  const bool starts_inside = s.t_near <= 0.0;
  const double t = starts_inside ? s.t_far : s.t_near;
  const Vec3 n_local = starts_inside ? s.n_far : s.n_near;
  const Vec2 n_xy = frame.direction_to_world({n_local.x, n_local.y});
  return RayHit{t, {n_xy.x, n_xy.y, n_local.z}};
}

std::optional<RayHit> intersect(const Ray3& ray, const Cylinder3& cylinder) noexcept {
  const Vec2 o = xy(ray.origin) - cylinder.centre;
  const Vec2 d = xy(ray.direction);
  const double r = cylinder.radius_m;
  Nearest nearest;

  // Side wall: |o + t d| = r, kept where the hit height is within the cylinder.
  const double a = norm_squared(d);
  if (a > 0.0) {
    const double b = dot(o, d);  // half the linear coefficient
    const double c = norm_squared(o) - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      for (const double t : {(-b - root) / a, (-b + root) / a}) {
        const double z = ray.origin.z + t * ray.direction.z;
        if (z >= cylinder.z_min_m && z <= cylinder.z_max_m) {
          const Vec2 n = (o + t * d) / r;
          nearest.offer(t, {n.x, n.y, 0.0});
        }
      }
    }
  }
  // Caps: the planes z_max (normal up) and z_min (normal down), kept inside the disc.
  if (ray.direction.z != 0.0) {
    for (const double z_cap : {cylinder.z_max_m, cylinder.z_min_m}) {
      const double t = (z_cap - ray.origin.z) / ray.direction.z;
      if (norm_squared(o + t * d) <= r * r) {
        nearest.offer(t, {0.0, 0.0, z_cap == cylinder.z_max_m ? 1.0 : -1.0});
      }
    }
  }
  return nearest.result();
}

}  // namespace erm::sim
