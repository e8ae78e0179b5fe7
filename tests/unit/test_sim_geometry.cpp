#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "sim/geometry/circle.hpp"
#include "sim/geometry/oriented_box.hpp"
#include "sim/geometry/pose.hpp"
#include "sim/geometry/ray.hpp"
#include "sim/geometry/road_piece.hpp"
#include "sim/geometry/vec.hpp"

using namespace erm::sim;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSqrt2 = std::numbers::sqrt2;

// Uniform in [lo, hi) from a fixed-seed generator (same draws on every platform).
double uniform(std::mt19937& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

// n points per edge, corners included.
std::vector<Vec2> boundary_samples(const OrientedBox2& box, int n) {
  const auto c = box.corners();
  std::vector<Vec2> points;
  for (int e = 0; e < 4; ++e) {
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(i) / n;
      points.push_back(c[e] + u * (c[(e + 1) % 4] - c[e]));
    }
  }
  return points;
}

}  // namespace

TEST_CASE("vectors and poses") {
  REQUIRE(dot(Vec2{1, 2}, Vec2{3, 4}) == 11.0);
  REQUIRE(cross(Vec2{1, 0}, Vec2{0, 1}) == 1.0);  // b to the left of a: positive
  REQUIRE(norm(Vec2{3, 4}) == 5.0);
  REQUIRE(norm(normalised(Vec2{3, 4})) == Approx(1.0));
  REQUIRE(normalised(Vec2{}) == Vec2{});
  REQUIRE(cross(Vec3{1, 0, 0}, Vec3{0, 1, 0}) == Vec3{0, 0, 1});
  REQUIRE(norm(Vec3{2, 3, 6}) == 7.0);

  const Pose2 pose{2.0, 1.0, kPi / 2};
  const Vec2 ahead = pose.to_world({1.0, 0.0});  // one metre forward = +y in the world
  REQUIRE(ahead.x == Approx(2.0));
  REQUIRE(ahead.y == Approx(2.0));
  const Vec2 left = pose.to_world({0.0, 1.0});  // one metre left = -x in the world
  REQUIRE(left.x == Approx(1.0));
  REQUIRE(left.y == Approx(1.0));
  const Pose2 odd{-3.0, 7.5, 2.2};
  const Vec2 back = odd.to_local(odd.to_world({1.25, -0.5}));
  REQUIRE(back.x == Approx(1.25).margin(1e-12));
  REQUIRE(back.y == Approx(-0.5).margin(1e-12));

  REQUIRE(wrap_angle(3 * kPi) == Approx(kPi));
  REQUIRE(wrap_angle(-kPi) == Approx(kPi));
  REQUIRE(wrap_angle(-0.5) == -0.5);
}

TEST_CASE("oriented box: corners and containment") {
  const OrientedBox2 box{{1.0, 2.0}, 2.0, 1.0, kPi / 2};  // 4 x 2, long axis along world y
  const auto c = box.corners();
  REQUIRE(c[0].x == Approx(0.0).margin(1e-12));  // front-left
  REQUIRE(c[0].y == Approx(4.0));
  REQUIRE(c[2].x == Approx(2.0));  // rear-right
  REQUIRE(c[2].y == Approx(0.0).margin(1e-12));
  REQUIRE(box.contains({1.0, 3.9}));
  REQUIRE(box.contains({1.9, 2.0}));
  REQUIRE_FALSE(box.contains({2.1, 2.0}));
  REQUIRE_FALSE(box.contains({1.0, 4.1}));
  REQUIRE(distance(box, Vec2{1.0, 7.0}) == Approx(3.0));
  REQUIRE(distance(box, Vec2{5.0, 8.0}) == Approx(5.0));  // corner (2, 4): 3-4-5
  REQUIRE(distance(box, Vec2{1.5, 2.5}) == 0.0);
}

TEST_CASE("oriented boxes: touching, a hair apart, overlapping") {
  const OrientedBox2 a{{0.0, 0.0}, 2.0, 1.0, 0.0};
  SECTION("edge to edge, exactly touching: overlap, distance 0") {
    const OrientedBox2 b{{4.0, 0.5}, 2.0, 1.0, 0.0};
    REQUIRE(overlaps(a, b));
    REQUIRE(signed_distance(a, b) == 0.0);
  }
  SECTION("separated by a hair") {
    const OrientedBox2 b{{4.0 + 1e-9, 0.5}, 2.0, 1.0, 0.0};
    REQUIRE_FALSE(overlaps(a, b));
    REQUIRE(distance(a, b) == Approx(1e-9).margin(1e-15));
  }
  SECTION("penetrating: minus the penetration depth") {
    const OrientedBox2 b{{3.0, 0.0}, 2.0, 1.0, 0.0};
    REQUIRE(overlaps(a, b));
    REQUIRE(signed_distance(a, b) == Approx(-1.0));
    REQUIRE(distance(a, b) == 0.0);
  }
  SECTION("one inside the other") {
    const OrientedBox2 big{{0.5, -0.5}, 5.0, 3.0, 0.3};
    const OrientedBox2 small{{1.0, 0.0}, 0.5, 0.25, 1.0};
    REQUIRE(overlaps(big, small));
    REQUIRE(overlaps(small, big));
    REQUIRE(signed_distance(big, small) < -1.0);
    REQUIRE(distance(small, big) == 0.0);
  }
  SECTION("corner to corner along a diagonal") {
    const OrientedBox2 b{{4.0 + 3.0, 2.0 + 4.0}, 2.0, 1.0, 0.0};  // corners (2,1) and (5,5)
    REQUIRE(distance(a, b) == Approx(5.0));
  }
}

TEST_CASE("oriented boxes rotated 45 degrees") {
  const OrientedBox2 square{{0.0, 0.0}, 1.0, 1.0, 0.0};
  SECTION("a diamond's corner against a face") {
    for (const double gap : {0.01, 1e-7}) {
      const OrientedBox2 diamond{{1.0 + kSqrt2 + gap, 0.3}, 1.0, 1.0, kPi / 4};
      CAPTURE(gap);
      REQUIRE_FALSE(overlaps(square, diamond));
      REQUIRE(distance(square, diamond) == Approx(gap).epsilon(1e-6));
    }
    const OrientedBox2 pushed{{1.0 + kSqrt2 - 0.01, 0.3}, 1.0, 1.0, kPi / 4};
    REQUIRE(overlaps(square, pushed));
    REQUIRE(signed_distance(square, pushed) == Approx(-0.01));
  }
  SECTION("separated only along the rotated box's own normal") {
    // The world-axis projections overlap; only the thin box's normal separates them, which a
    // test on axis-aligned bounds alone would get wrong.
    const OrientedBox2 thin{{0.0, 0.0}, 3.0, 0.5, kPi / 4};
    const OrientedBox2 small{{1.5, -1.5}, 0.5, 0.5, 0.0};
    REQUIRE_FALSE(overlaps(thin, small));
    REQUIRE_FALSE(overlaps(small, thin));
    // Closest features: the thin box's right face and the small box's corner (1, -1).
    REQUIRE(distance(thin, small) == Approx(2.0 / kSqrt2 - 0.5));
  }
}

TEST_CASE("box clearance against a brute-force reference on sampled boundaries") {
  // The reference is the smallest distance between boundary samples (n per edge, corners
  // included). It can only exceed the exact gap, by at most half the sample spacing h: one end
  // of the exact closest pair is a corner (sampled exactly), the other lies within h/2 of a
  // sample. Overlap is referenced by containment of any sample in the other box.
  std::mt19937 rng(20240611u);
  constexpr int kPerEdge = 250;
  int apart = 0, overlapping = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const OrientedBox2 a{{0.0, 0.0}, uniform(rng, 0.3, 2.5), uniform(rng, 0.3, 1.5), uniform(rng, -kPi, kPi)};
    const OrientedBox2 b{{uniform(rng, -5.0, 5.0), uniform(rng, -5.0, 5.0)}, uniform(rng, 0.3, 2.5), uniform(rng, 0.3, 1.5), uniform(rng, -kPi, kPi)};
    const auto pa = boundary_samples(a, kPerEdge);
    const auto pb = boundary_samples(b, kPerEdge);
    const double h = 2.0 * std::max({a.half_length_m, a.half_width_m, b.half_length_m, b.half_width_m}) / kPerEdge;
    double reference = 1e300;
    bool sample_inside = false;
    for (const Vec2& p : pa) {
      sample_inside = sample_inside || b.contains(p);
      for (const Vec2& q : pb) reference = std::min(reference, norm(p - q));
    }
    for (const Vec2& q : pb) sample_inside = sample_inside || a.contains(q);

    const double exact = signed_distance(a, b);
    CAPTURE(trial, exact, reference, h);
    if (std::abs(exact) < h) continue;  // too close to call from samples
    REQUIRE(overlaps(a, b) == sample_inside);
    if (exact > 0.0) {
      ++apart;
      REQUIRE(exact <= reference + 1e-12);
      REQUIRE(reference - exact <= 0.5 * h);
      REQUIRE(distance(b, a) == Approx(exact).epsilon(1e-12));
    } else {
      ++overlapping;
    }
  }
  REQUIRE(apart >= 20);  // the trials cover both cases
  REQUIRE(overlapping >= 5);
}

TEST_CASE("box against circle") {
  const OrientedBox2 box{{0.0, 0.0}, 2.0, 1.0, 0.0};
  REQUIRE(distance(box, Circle2{{3.5, 0.0}, 1.0}) == Approx(0.5));
  REQUIRE(distance(box, Circle2{{5.0, 5.0}, 1.0}) == Approx(4.0));  // corner (2, 1): 3-4-5
  REQUIRE(overlaps(box, Circle2{{3.0, 0.0}, 1.0}));                 // touching
  REQUIRE(signed_distance(box, Circle2{{3.0, 0.0}, 1.0}) == 0.0);
  REQUIRE_FALSE(overlaps(box, Circle2{{3.0 + 1e-9, 0.0}, 1.0}));
  // Centre inside: leaves through the nearest side (0.5 away) plus its radius.
  REQUIRE(signed_distance(box, Circle2{{1.5, 0.2}, 0.2}) == Approx(-0.7));
  REQUIRE(distance(box, Circle2{{1.5, 0.2}, 0.2}) == 0.0);
  const OrientedBox2 turned{{0.0, 0.0}, 2.0, 1.0, kPi / 2};  // long axis along y
  REQUIRE(distance(turned, Circle2{{0.0, 3.5}, 1.0}) == Approx(0.5));
  REQUIRE(distance(turned, Circle2{{2.5, 0.0}, 1.0}) == Approx(0.5));
}

TEST_CASE("ray against the ground plane") {
  const auto hit = intersect_ground({{0.0, 0.0, 1.5}, {1.0, 0.0, -0.5}});
  REQUIRE(hit);
  REQUIRE(hit->t == Approx(3.0));  // lands at (3, 0, 0)
  REQUIRE(hit->normal == Vec3{0.0, 0.0, 1.0});
  REQUIRE_FALSE(intersect_ground({{0.0, 0.0, 1.5}, {1.0, 0.0, 0.0}}));  // parallel
  REQUIRE_FALSE(intersect_ground({{0.0, 0.0, 1.5}, {1.0, 0.0, 0.1}}));  // towards the sky
  const auto from_below = intersect_ground({{0.0, 0.0, -2.0}, {0.0, 0.0, 4.0}});
  REQUIRE(from_below);
  REQUIRE(from_below->t == Approx(0.5));  // t counts lengths of the direction
  REQUIRE(from_below->normal == Vec3{0.0, 0.0, -1.0});
}

TEST_CASE("ray against a yawed box") {
  const Box3 wall{{{10.0, 0.0}, 1.0, 2.0, 0.0}, 0.0, 3.0};
  SECTION("head on") {
    const auto hit = intersect({{0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}}, wall);
    REQUIRE(hit);
    REQUIRE(hit->t == Approx(9.0));
    REQUIRE(hit->normal == Vec3{-1.0, 0.0, 0.0});
    const auto scaled = intersect({{0.0, 0.0, 1.0}, {2.0, 0.0, 0.0}}, wall);
    REQUIRE(scaled->t == Approx(4.5));
  }
  SECTION("rotated 45 degrees: the slanted face") {
    // Corners at (10 - sqrt2, 0), (10, sqrt2), ...; the ray y = 0.5 meets the local +y face,
    // the line y = x - (10 - sqrt2), at x = 10 - sqrt2 + 0.5.
    const Box3 diamond{{{10.0, 0.0}, 1.0, 1.0, kPi / 4}, 0.0, 3.0};
    const auto hit = intersect({{0.0, 0.5, 1.0}, {1.0, 0.0, 0.0}}, diamond);
    REQUIRE(hit);
    REQUIRE(hit->t == Approx(10.0 - kSqrt2 + 0.5));
    REQUIRE(hit->normal.x == Approx(-1.0 / kSqrt2));
    REQUIRE(hit->normal.y == Approx(1.0 / kSqrt2));
    REQUIRE(hit->normal.z == 0.0);
  }
  SECTION("roof, over the top, underneath, behind") {
    const auto roof = intersect({{10.0, 0.5, 10.0}, {0.0, 0.0, -1.0}}, wall);
    REQUIRE(roof);
    REQUIRE(roof->t == Approx(7.0));
    REQUIRE(roof->normal == Vec3{0.0, 0.0, 1.0});
    REQUIRE_FALSE(intersect({{0.0, 0.0, 3.5}, {1.0, 0.0, 0.0}}, wall));
    const Box3 raised{{{10.0, 0.0}, 1.0, 2.0, 0.0}, 1.0, 3.0};
    REQUIRE_FALSE(intersect({{0.0, 0.0, 0.5}, {1.0, 0.0, 0.0}}, raised));
    REQUIRE_FALSE(intersect({{0.0, 0.0, 1.0}, {-1.0, 0.0, 0.0}}, wall));
    REQUIRE_FALSE(intersect({{0.0, 2.5, 1.0}, {1.0, 0.0, 0.0}}, wall));  // passes beside
  }
  SECTION("from inside: the face it leaves through") {
    const auto hit = intersect({{10.0, 0.0, 1.0}, {1.0, 0.0, 0.0}}, wall);
    REQUIRE(hit);
    REQUIRE(hit->t == Approx(1.0));
    REQUIRE(hit->normal == Vec3{1.0, 0.0, 0.0});
  }
}

TEST_CASE("ray against a vertical cylinder") {
  const Cylinder3 pole{{5.0, 0.0}, 0.5, 0.0, 4.0};
  const auto centre = intersect({{0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}}, pole);
  REQUIRE(centre);
  REQUIRE(centre->t == Approx(4.5));
  REQUIRE(centre->normal.x == Approx(-1.0));
  REQUIRE(centre->normal.y == Approx(0.0).margin(1e-12));
  // Off-centre by 0.3: x = 5 - sqrt(0.25 - 0.09) = 4.6, normal (-0.4, 0.3) / 0.5.
  const auto glancing = intersect({{0.0, 0.3, 1.0}, {1.0, 0.0, 0.0}}, pole);
  REQUIRE(glancing);
  REQUIRE(glancing->t == Approx(4.6));
  REQUIRE(glancing->normal.x == Approx(-0.8));
  REQUIRE(glancing->normal.y == Approx(0.6));
  REQUIRE_FALSE(intersect({{0.0, 0.6, 1.0}, {1.0, 0.0, 0.0}}, pole));  // passes beside
  REQUIRE_FALSE(intersect({{0.0, 0.0, 4.5}, {1.0, 0.0, 0.0}}, pole));  // over the top
  // Descending ray over the side wall's top edge (z = 4.2 at x = 4.5) onto the cap at x = 5.
  const auto cap = intersect({{0.0, 0.0, 6.0}, {1.0, 0.0, -0.4}}, pole);
  REQUIRE(cap);
  REQUIRE(cap->t == Approx(5.0));
  REQUIRE(cap->normal == Vec3{0.0, 0.0, 1.0});
  const auto inside = intersect({{5.0, 0.0, 2.0}, {0.0, -2.0, 0.0}}, pole);
  REQUIRE(inside);
  REQUIRE(inside->t == Approx(0.25));
  REQUIRE(inside->normal.y == Approx(-1.0));
}

TEST_CASE("segment queries") {
  const Segment2 road{{0.0, 0.0}, {10.0, 0.0}};
  auto p = project(road, {3.0, 2.0});
  REQUIRE(p.s_m == Approx(3.0));
  REQUIRE(p.lateral_m == Approx(2.0));  // left of travel
  REQUIRE(p.distance_m == Approx(2.0));
  p = project(road, {-4.0, -3.0});  // before the start, on the right
  REQUIRE(p.s_m == 0.0);
  REQUIRE(p.lateral_m == Approx(-3.0));
  REQUIRE(p.distance_m == Approx(5.0));
  p = project(road, {13.0, 4.0});
  REQUIRE(p.s_m == Approx(10.0));
  REQUIRE(p.distance_m == Approx(5.0));
  const Segment2 diagonal{{0.0, 0.0}, {3.0, 4.0}};
  p = project(diagonal, {4.0, 3.0});
  REQUIRE(p.s_m == Approx(4.8));         // (4, 3) . (0.6, 0.8)
  REQUIRE(p.lateral_m == Approx(-1.4));  // right of travel
  REQUIRE(diagonal.heading_at(1.0) == Approx(std::atan2(4.0, 3.0)));
  REQUIRE(diagonal.point_at(2.5).x == Approx(1.5));
}

TEST_CASE("arc queries: a left-hand quarter circle") {
  // Centre (0, 0), radius 10, from (0, -10) heading +x, counter-clockwise to (10, 0).
  const Arc2 arc{{0.0, 0.0}, 10.0, -kPi / 2, kPi / 2};
  REQUIRE(arc.length_m() == Approx(5.0 * kPi));
  REQUIRE(arc.heading_at(0.0) == Approx(0.0).margin(1e-15));
  REQUIRE(arc.heading_at(arc.length_m()) == Approx(kPi / 2));
  REQUIRE(arc.point_at(arc.length_m()).x == Approx(10.0));

  auto p = project(arc, {0.0, -10.0});
  REQUIRE(p.s_m == Approx(0.0).margin(1e-12));
  REQUIRE(p.lateral_m == Approx(0.0).margin(1e-12));
  const Vec2 inside = 8.0 * unit_at(-kPi / 4);  // half-way round, 2 m towards the centre
  p = project(arc, inside);
  REQUIRE(p.s_m == Approx(10.0 * kPi / 4));
  REQUIRE(p.lateral_m == Approx(2.0));  // inside a left-hand curve is left
  REQUIRE(p.distance_m == Approx(2.0));
  p = project(arc, 12.0 * unit_at(-kPi / 4));
  REQUIRE(p.lateral_m == Approx(-2.0));
  p = project(arc, {12.0, 3.0});  // past the end: the end point (10, 0) is closest
  REQUIRE(p.s_m == Approx(arc.length_m()));
  REQUIRE(p.distance_m == Approx(std::sqrt(13.0)));
  REQUIRE(p.lateral_m == Approx(10.0 - std::sqrt(153.0)));
  p = project(arc, {-3.0, -11.0});  // before the start
  REQUIRE(p.s_m == 0.0);
  REQUIRE(p.distance_m == Approx(std::sqrt(10.0)));
}

TEST_CASE("arc queries: a right-hand quarter circle") {
  // From (0, 10) heading +x, clockwise round the centre (0, 0) to (10, 0).
  const Arc2 arc{{0.0, 0.0}, 10.0, kPi / 2, -kPi / 2};
  REQUIRE(arc.heading_at(0.0) == Approx(0.0).margin(1e-15));
  REQUIRE(arc.heading_at(arc.length_m()) == Approx(-kPi / 2));
  const auto p = project(arc, 8.0 * unit_at(kPi / 4));
  REQUIRE(p.s_m == Approx(10.0 * kPi / 4));
  REQUIRE(p.lateral_m == Approx(-2.0));  // inside a right-hand curve is right
}

TEST_CASE("arc queries against a densely sampled arc") {
  std::mt19937 rng(7u);
  for (int trial = 0; trial < 40; ++trial) {
    const Arc2 arc{{uniform(rng, -5, 5), uniform(rng, -5, 5)}, uniform(rng, 5, 40), uniform(rng, -kPi, kPi), uniform(rng, -2.5, 2.5)};
    const Vec2 point = arc.centre + uniform(rng, 0.0, 60.0) * unit_at(uniform(rng, -kPi, kPi));
    constexpr int kSamples = 20000;
    double best = 1e300, best_s = 0.0;
    for (int i = 0; i <= kSamples; ++i) {
      const double s = arc.length_m() * i / kSamples;
      const double d = norm(point - arc.point_at(s));
      if (d < best) {
        best = d;
        best_s = s;
      }
    }
    const auto p = project(arc, point);
    const double spacing = arc.length_m() / kSamples;
    CAPTURE(trial, p.s_m, best_s, p.distance_m, best);
    REQUIRE(p.distance_m <= best + 1e-9);
    REQUIRE(best - p.distance_m <= spacing);
    REQUIRE(norm(arc.point_at(p.s_m) - p.closest) == Approx(0.0).margin(1e-9));
    // The arc-length of the closest point, unless two points tie (equidistant ends).
    if (std::abs(norm(point - arc.point_at(0.0)) - norm(point - arc.point_at(arc.length_m()))) > 0.1) {
      REQUIRE(std::abs(p.s_m - best_s) <= 2.0 * spacing + 1e-3 * arc.radius_m);
    }
  }
}
