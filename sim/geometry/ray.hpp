#pragma once
// Ray intersections for the renderer: the ground plane, yawed boxes (buildings, obstacles,
// cars) and vertical cylinders (poles, trunks). Each returns the nearest hit at t > 0 along
// origin + t * direction and the outward surface normal there. t is in units of |direction|:
// a metre when the direction is a unit vector.

#include <optional>

#include "sim/geometry/oriented_box.hpp"
#include "sim/geometry/vec.hpp"

namespace erm::sim {

struct Ray3 {
  Vec3 origin;
  Vec3 direction;  // need not be unit length; must not be zero
};

struct RayHit {
  double t = 0.0;
  Vec3 normal;  // unit, pointing out of the surface that was hit
};

// A box standing on (or above) the ground: footprint rectangle extruded over [z_min_m, z_max_m].
struct Box3 {
  OrientedBox2 footprint;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

// A vertical cylinder with flat caps: base centre `centre`, radius, over [z_min_m, z_max_m].
struct Cylinder3 {
  Vec2 centre;
  double radius_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

// The plane z = 0. The normal faces the side the ray comes from (+z from above).
std::optional<RayHit> intersect_ground(const Ray3& ray) noexcept;

// Slab method in the box's local frame (the ray is rotated by -yaw, which keeps t unchanged).
// A ray starting inside hits the face it leaves through.
std::optional<RayHit> intersect(const Ray3& ray, const Box3& box) noexcept;

// Side wall by the 2-D quadratic, caps by the planes z_min/z_max. A ray starting inside hits
// the surface it leaves through.
std::optional<RayHit> intersect(const Ray3& ray, const Cylinder3& cylinder) noexcept;

}  // namespace erm::sim
