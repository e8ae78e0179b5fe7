#pragma once
// Plain 2-D and 3-D vectors for the simulator's world, renderer and collision checks. Double
// precision throughout: positions reach a few hundred metres and clearances matter to the
// millimetre.
//
// World frame (ISO 8855 style): x forward/east, y left/north, z up; angles counter-clockwise.

#include <cmath>

namespace erm::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) noexcept { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) noexcept { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator-(Vec2 a) noexcept { return {-a.x, -a.y}; }
constexpr Vec2 operator*(double s, Vec2 a) noexcept { return {s * a.x, s * a.y}; }
constexpr Vec2 operator*(Vec2 a, double s) noexcept { return {s * a.x, s * a.y}; }
constexpr Vec2 operator/(Vec2 a, double s) noexcept { return {a.x / s, a.y / s}; }
constexpr Vec2& operator+=(Vec2& a, Vec2 b) noexcept { return a = a + b; }
constexpr Vec2& operator-=(Vec2& a, Vec2 b) noexcept { return a = a - b; }
constexpr bool operator==(Vec2 a, Vec2 b) noexcept { return a.x == b.x && a.y == b.y; }

constexpr double dot(Vec2 a, Vec2 b) noexcept { return a.x * b.x + a.y * b.y; }
// z component of the 3-D cross product: positive when b lies counter-clockwise (left) of a.
constexpr double cross(Vec2 a, Vec2 b) noexcept { return a.x * b.y - a.y * b.x; }
// a rotated by +90 degrees: the left-hand normal of a direction.
constexpr Vec2 perp(Vec2 a) noexcept { return {-a.y, a.x}; }
// sqrt of the dot product, not std::hypot: glibc's hypot guards against overflow that metre-scale
// coordinates never reach, at several times the cost (it showed in the renderer's profile).
inline double norm(Vec2 a) noexcept { return std::sqrt(dot(a, a)); }
constexpr double norm_squared(Vec2 a) noexcept { return dot(a, a); }
// The unit vector along a; the zero vector stays zero (callers never divide by zero).
inline Vec2 normalised(Vec2 a) noexcept {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec2{};
}
// Unit vector at angle_rad from the x axis.
inline Vec2 unit_at(double angle_rad) noexcept { return {std::cos(angle_rad), std::sin(angle_rad)}; }

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) noexcept { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, Vec3 a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) noexcept { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator/(Vec3 a, double s) noexcept { return {a.x / s, a.y / s, a.z / s}; }
constexpr Vec3& operator+=(Vec3& a, Vec3 b) noexcept { return a = a + b; }
constexpr Vec3& operator-=(Vec3& a, Vec3 b) noexcept { return a = a - b; }
constexpr bool operator==(Vec3 a, Vec3 b) noexcept { return a.x == b.x && a.y == b.y && a.z == b.z; }

constexpr double dot(Vec3 a, Vec3 b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) noexcept { return std::sqrt(dot(a, a)); }
constexpr double norm_squared(Vec3 a) noexcept { return dot(a, a); }
inline Vec3 normalised(Vec3 a) noexcept {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{};
}

constexpr Vec2 xy(Vec3 a) noexcept { return {a.x, a.y}; }

}  // namespace erm::sim
