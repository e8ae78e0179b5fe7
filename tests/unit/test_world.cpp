#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "sim/geometry/circle.hpp"
#include "sim/geometry/oriented_box.hpp"
#include "sim/world/colour.hpp"
#include "sim/world/cross_section.hpp"
#include "sim/world/ground.hpp"
#include "sim/world/town_layout.hpp"
#include "sim/world/town_map.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm::sim;
namespace xs = erm::sim::cross_section;

namespace {

constexpr double kPi = std::numbers::pi;

// Built once: the lookup grids take a moment, and every test reads the same nominal town.
const TownMap& town() {
  static const TownMap map;
  return map;
}

double uniform(std::mt19937& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

// Distance between two arc lengths round the loop.
double loop_distance(const RoadLoop& road, double a_m, double b_m) {
  const double d = std::abs(a_m - b_m);
  return std::min(d, road.length_m() - d);
}

std::vector<Vec2> centreline_samples(const RoadLoop& road, double spacing_m) {
  std::vector<Vec2> points;
  for (double s = 0.0; s < road.length_m(); s += spacing_m) {
    points.push_back(road.pose_at(s).position());
  }
  return points;
}

}  // namespace

TEST_CASE("the loop's pieces join continuously and close", "[world][road]") {
  const RoadLoop& road = town().road();
  const auto pieces = road.pieces();
  double total_m = 0.0;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const RoadPiece& here = pieces[i];
    const RoadPiece& next = pieces[(i + 1) % pieces.size()];
    CAPTURE(i);
    REQUIRE(norm(here.point_at(here.length_m) - next.point_at(0.0)) < 1e-9);
    REQUIRE(std::abs(wrap_angle(here.heading_at(here.length_m) - next.heading_at(0.0))) < 1e-12);
    REQUIRE(here.start_s_m == Approx(total_m).margin(1e-9));
    total_m += here.length_m;
  }
  REQUIRE(road.length_m() == Approx(total_m).margin(1e-9));
  REQUIRE(road.closure_gap_m() < 1e-9);
  const Vec2 just_before_end = road.pose_at(road.length_m() - 1e-9).position();
  REQUIRE(norm(just_before_end - road.pose_at(0.0).position()) < 1e-6);
}

TEST_CASE("the loop is long and varied", "[world][road]") {
  const RoadLoop& road = town().road();
  REQUIRE(road.length_m() > 1200.0);
  REQUIRE(road.length_m() < 2000.0);
  std::set<double> radii;
  int right_curves = 0;
  for (const RoadPiece& piece : road.pieces()) {
    if (piece.is_arc) {
      radii.insert(piece.arc.radius_m);
      if (piece.arc.sweep_rad < 0.0) ++right_curves;
    } else {
      CAPTURE(piece.start_s_m);
      REQUIRE(piece.length_m >= 60.0);
      REQUIRE(piece.length_m <= 220.0);
    }
  }
  REQUIRE(radii.size() >= 4);
  REQUIRE(*radii.begin() >= 25.0);
  REQUIRE(right_curves >= 2);
}

TEST_CASE("the loop never comes near itself", "[world][road]") {
  // Far apart along s means far apart in the plane: both roads, their sidewalks and the
  // buildings between them fit.
  const RoadLoop& road = town().road();
  constexpr double kSpacing_m = 2.0;
  const std::vector<Vec2> points = centreline_samples(road, kSpacing_m);
  double closest_m = 1e9;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const double along_m = loop_distance(road, kSpacing_m * static_cast<double>(i),
                                           kSpacing_m * static_cast<double>(j));
      if (along_m > 60.0) closest_m = std::min(closest_m, norm(points[i] - points[j]));
    }
  }
  REQUIRE(closest_m >= 30.0);
}

TEST_CASE("pose, lanes and curvature along the loop", "[world][road]") {
  const RoadLoop& road = town().road();
  // s wraps into [0, L).
  REQUIRE(road.wrap_s(-1.0) == Approx(road.length_m() - 1.0));
  REQUIRE(road.wrap_s(road.length_m() + 2.5) == Approx(2.5));
  REQUIRE(road.wrap_s(road.length_m()) == 0.0);
  const Pose2 start = road.pose_at(0.0);
  REQUIRE(start.x_m == Approx(0.0).margin(1e-12));
  REQUIRE(start.yaw_rad == Approx(0.0).margin(1e-12));

  for (const RoadPiece& piece : road.pieces()) {
    const double mid_s = piece.start_s_m + 0.5 * piece.length_m;
    const Pose2 centre = road.pose_at(mid_s);
    REQUIRE(norm(centre.position() - piece.point_at(0.5 * piece.length_m)) < 1e-9);
    if (piece.is_arc) {
      const double sign = piece.arc.sweep_rad > 0.0 ? 1.0 : -1.0;
      REQUIRE(road.curvature_at(mid_s) == Approx(sign / piece.arc.radius_m));
    } else {
      REQUIRE(road.curvature_at(mid_s) == 0.0);
    }
    // Driving on the right: the forward lane is right of +s, the backward lane left, facing -s.
    const Pose2 forward = road.lane_pose(mid_s, Lane::forward);
    const Pose2 backward = road.lane_pose(mid_s, Lane::backward);
    REQUIRE(centre.to_local(forward.position()).y == Approx(-1.75));
    REQUIRE(centre.to_local(backward.position()).y == Approx(1.75));
    REQUIRE(centre.to_local(forward.position()).x == Approx(0.0).margin(1e-9));
    REQUIRE(wrap_angle(forward.yaw_rad - centre.yaw_rad) == Approx(0.0).margin(1e-12));
    REQUIRE(std::abs(wrap_angle(backward.yaw_rad - centre.yaw_rad)) == Approx(kPi));
  }
}

TEST_CASE("locate agrees with projecting onto every piece", "[world][road]") {
  const RoadLoop& road = town().road();
  std::mt19937 rng(7);
  for (int i = 0; i < 20000; ++i) {
    // Mostly near the road, some anywhere over (and beyond) the map.
    Vec2 p;
    if (i % 4 != 0) {
      p = road.offset_point(uniform(rng, 0.0, road.length_m()), uniform(rng, -20.0, 20.0));
    } else {
      p = {uniform(rng, -200.0, 550.0), uniform(rng, -200.0, 650.0)};
    }
    const RoadFrame fast = road.locate(p);
    const RoadFrame slow = road.locate_brute_force(p);
    CAPTURE(p.x, p.y);
    REQUIRE(loop_distance(road, fast.s_m, slow.s_m) < 1e-9);
    REQUIRE(std::abs(fast.lateral_m - slow.lateral_m) < 1e-9);
    REQUIRE(std::abs(fast.distance_m - slow.distance_m) < 1e-9);
    REQUIRE(fast.s_m >= 0.0);
    REQUIRE(fast.s_m < road.length_m());
  }
}

TEST_CASE("locate inverts the road frame within the road band", "[world][road]") {
  const RoadLoop& road = town().road();
  std::mt19937 rng(11);
  for (int i = 0; i < 5000; ++i) {
    const double s = uniform(rng, 0.0, road.length_m());
    const double lateral = uniform(rng, -xs::kSidewalkOuter_m, xs::kSidewalkOuter_m);
    const Vec2 p = road.offset_point(s, lateral);
    const RoadFrame frame = road.locate(p);
    CAPTURE(s, lateral);
    REQUIRE(loop_distance(road, frame.s_m, s) < 1e-9);
    REQUIRE(frame.lateral_m == Approx(lateral).margin(1e-9));
    REQUIRE(norm(road.offset_point(frame.s_m, frame.lateral_m) - p) < 1e-9);
  }
}

TEST_CASE("queries allocate nothing", "[world]") {
  const TownMap& map = town();
  std::array<ObjectRef, 64> near{};
  erm::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    const Vec2 p = map.road().offset_point(13.0 * i, -1.75);
    sink += map.road().locate(p).s_m + map.road().curvature_at(13.0 * i);
    sink += static_cast<double>(map.ground_at(p).colour.r);
    sink += static_cast<double>(map.objects_near({p, 2.35, 0.925, 0.0}, 1.0, near));
    sink += map.road().lane_pose(13.0 * i, Lane::backward).x_m;
  }
  REQUIRE(scope.allocations() == 0);
  REQUIRE(sink > 0.0);
}

TEST_CASE("ground bands across the road", "[world][ground]") {
  const RoadLoop& road = town().road();
  // On the first straight, on a dash (s mod 9 in [0, 3)) and in a gap.
  const double on_dash = 9.0 * 5 + 1.5, in_gap = 9.0 * 5 + 6.0;
  const auto kind_at = [&](double s, double lateral) {
    return ground_at(road, road.offset_point(s, lateral)).kind;
  };
  REQUIRE(kind_at(on_dash, 0.0) == GroundKind::centre_marking);
  REQUIRE(kind_at(on_dash, 0.05) == GroundKind::centre_marking);
  REQUIRE(kind_at(in_gap, 0.0) == GroundKind::lane);
  REQUIRE(kind_at(on_dash, 0.2) == GroundKind::lane);
  for (const double side : {-1.0, 1.0}) {
    REQUIRE(kind_at(on_dash, side * 1.75) == GroundKind::lane);
    REQUIRE(kind_at(on_dash, side * 3.3) == GroundKind::edge_marking);
    REQUIRE(kind_at(in_gap, side * 3.3) == GroundKind::edge_marking);  // solid
    REQUIRE(kind_at(on_dash, side * 3.45) == GroundKind::lane);        // the gutter
    REQUIRE(kind_at(on_dash, side * 3.6) == GroundKind::kerb);
    REQUIRE(kind_at(on_dash, side * 5.0) == GroundKind::sidewalk);
    REQUIRE(kind_at(on_dash, side * 7.0) == GroundKind::verge);
    REQUIRE(kind_at(on_dash, side * 60.0) == GroundKind::verge);
  }
  // The kerb and sidewalk stand proud; markings are white; nothing on the ground is obstacle-like.
  const GroundSample kerb = ground_at(road, road.offset_point(on_dash, 3.6));
  REQUIRE(kerb.height_m == Approx(0.15));
  REQUIRE(ground_at(road, road.offset_point(on_dash, 0.0)).colour == kMarkingColour);
  for (const Rgb c : {kAsphaltColour, kMarkingColour, kKerbColour, kSidewalkColour, kVergeColour}) {
    REQUIRE_FALSE(is_obstacle_like(c));
  }
  // In a curve too (the tightest, R = 25 m), where the lateral offset is radial.
  const RoadPiece& tight = road.pieces()[7];
  REQUIRE(tight.arc.radius_m == 25.0);
  const double s = tight.start_s_m + 20.0;
  REQUIRE(kind_at(s, -3.6) == GroundKind::kerb);
  REQUIRE(kind_at(s, 3.3) == GroundKind::edge_marking);
  REQUIRE(kind_at(s, 4.5) == GroundKind::sidewalk);
}

TEST_CASE("uniform_ground_kind names a band only when the whole range lies inside it",
          "[world][ground]") {
  REQUIRE(uniform_ground_kind(0.5, 3.0) == GroundKind::lane);
  REQUIRE(uniform_ground_kind(4.0, 5.5) == GroundKind::sidewalk);
  REQUIRE(uniform_ground_kind(6.0, 1e6) == GroundKind::verge);
  REQUIRE(uniform_ground_kind(3.27, 3.38) == GroundKind::edge_marking);
  REQUIRE_FALSE(uniform_ground_kind(0.0, 0.05));                  // the dashes depend on s
  REQUIRE_FALSE(uniform_ground_kind(3.0, 3.3));                   // lane into edge line
  REQUIRE_FALSE(uniform_ground_kind(3.0, 3.45));                  // lane, edge line, gutter: lane at both ends
  REQUIRE_FALSE(uniform_ground_kind(5.5, 6.0));                   // sidewalk into verge
  REQUIRE_FALSE(uniform_ground_kind(0.2, xs::kEdgeLineInner_m));  // a boundary itself is out
}

// The renderer asks TownMap::ground_at (through the grid) for every ground ray: it must answer
// exactly as ground_at on the road, or frames would change.
TEST_CASE("the ground grid answers exactly as ground_at", "[world][ground]") {
  const TownMap& map = town();
  const RoadLoop& road = map.road();
  // Most cells answer without a projection; the rest mostly with one piece's.
  INFO("uniform " << map.ground_grid().uniform_fraction() << ", one piece "
                  << map.ground_grid().single_piece_fraction());
  REQUIRE(map.ground_grid().uniform_fraction() > 0.9);
  REQUIRE(map.ground_grid().uniform_fraction() + map.ground_grid().single_piece_fraction() > 0.99);
  std::mt19937 rng(5);
  std::size_t checked = 0;
  const auto same = [&](Vec2 p) {
    const GroundSample grid = map.ground_at(p), direct = ground_at(road, p);
    ++checked;
    return grid.kind == direct.kind && grid.colour == direct.colour &&
           grid.height_m == direct.height_m;
  };
  // Across the road everywhere along it, densely enough to cross every band edge and dash end
  // (and so every kind of cell: uniform, one piece, unknown), plus points all over the map,
  // beyond the grid included.
  for (int i = 0; i < 200000; ++i) {
    const Vec2 p = road.offset_point(uniform(rng, 0.0, road.length_m()), uniform(rng, -12.0, 12.0));
    CAPTURE(p.x, p.y);
    REQUIRE(same(p));
  }
  for (int i = 0; i < 100000; ++i) {
    const Vec2 p{uniform(rng, -300.0, 650.0), uniform(rng, -300.0, 750.0)};
    CAPTURE(p.x, p.y);
    REQUIRE(same(p));
  }
  // Grid lines themselves (cell boundaries of both grids) near the start of the loop.
  for (int i = -200; i <= 200; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const Vec2 p = road.grid_origin() + Vec2{0.25 * (i + 800), 0.25 * (j + 360)};
      CAPTURE(p.x, p.y);
      REQUIRE(same(p));
    }
  }
  REQUIRE(checked > 300000);
}

TEST_CASE("the obstacle-like colour rule", "[world][colour]") {
  REQUIRE(is_obstacle_like({0, 200, 0}));    // green car
  REQUIRE(is_obstacle_like({220, 20, 20}));  // red car
  REQUIRE(is_obstacle_like({20, 40, 220}));  // blue car
  REQUIRE(is_obstacle_like({255, 140, 0}));  // orange car
  REQUIRE_FALSE(is_obstacle_like({128, 128, 128}));
  REQUIRE_FALSE(is_obstacle_like({214, 200, 170}));  // beige
  REQUIRE_FALSE(is_obstacle_like({120, 140, 110}));  // muted green: saturation 0.21
  REQUIRE_FALSE(is_obstacle_like({230, 220, 30}));   // yellow is not an obstacle colour here
  const Hsv hsv = to_hsv({255, 0, 0});
  REQUIRE(hsv.hue_deg == Approx(0.0));
  REQUIRE(hsv.saturation == Approx(1.0));
  REQUIRE(to_hsv({0, 0, 255}).hue_deg == Approx(240.0));
}

TEST_CASE("street furniture stays off the road and apart", "[world][furniture]") {
  const TownMap& map = town();
  const RoadLoop& road = map.road();
  REQUIRE(map.buildings().size() >= 60);
  REQUIRE(map.poles().size() >= 40);
  REQUIRE(map.trees().size() >= 60);

  // Round footprints (poles and tree crowns) clear of lanes and kerbs; buildings at least 1 m
  // behind the sidewalk, checked against dense centreline samples.
  std::vector<Circle2> circles;
  for (const Pole& p : map.poles()) circles.push_back({p.cylinder.centre, p.cylinder.radius_m});
  for (const Tree& t : map.trees()) {
    circles.push_back(t.footprint());
    REQUIRE(t.trunk.radius_m < t.crown.radius_m);
    REQUIRE(t.crown.z_min_m < t.trunk.z_max_m);
  }
  for (const Circle2& c : circles) {
    REQUIRE(road.locate_brute_force(c.centre).distance_m - c.radius_m >= xs::kKerbOuter_m);
  }
  const std::vector<Vec2> centreline = centreline_samples(road, 0.5);
  for (const Building& b : map.buildings()) {
    double closest_m = 1e9;
    for (const Vec2 p : centreline) closest_m = std::min(closest_m, distance(b.box.footprint, p));
    REQUIRE(closest_m >= xs::kBuildingMinSetback_m);
  }

  // No two objects overlap.
  for (std::size_t i = 0; i < circles.size(); ++i) {
    for (std::size_t j = i + 1; j < circles.size(); ++j) {
      const double apart_m = norm(circles[i].centre - circles[j].centre);
      REQUIRE(apart_m > circles[i].radius_m + circles[j].radius_m);
    }
  }
  const auto buildings = map.buildings();
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    for (const Circle2& c : circles) REQUIRE_FALSE(overlaps(buildings[i].box.footprint, c));
    for (std::size_t j = i + 1; j < buildings.size(); ++j) {
      REQUIRE_FALSE(overlaps(buildings[i].box.footprint, buildings[j].box.footprint));
    }
  }
}

TEST_CASE("buildings vary and nothing looks like an obstacle", "[world][furniture]") {
  const TownMap& map = town();
  std::set<std::tuple<int, int, int>> colours;
  double lowest_m = 1e9, highest_m = 0.0;
  for (const Building& b : map.buildings()) {
    colours.insert({b.colour.r, b.colour.g, b.colour.b});
    lowest_m = std::min(lowest_m, b.box.z_max_m);
    highest_m = std::max(highest_m, b.box.z_max_m);
    REQUIRE(b.box.z_min_m == 0.0);
    REQUIRE_FALSE(is_obstacle_like(b.colour));
  }
  REQUIRE(colours.size() >= 5);
  REQUIRE(lowest_m < 10.0);
  REQUIRE(highest_m > 20.0);
  for (const Pole& p : map.poles()) REQUIRE_FALSE(is_obstacle_like(p.colour));
  for (const Tree& t : map.trees()) {
    REQUIRE_FALSE(is_obstacle_like(t.trunk_colour));
    REQUIRE_FALSE(is_obstacle_like(t.crown_colour));
  }
}

TEST_CASE("the furniture layout is fixed by the map", "[world][furniture]") {
  const TownMap other;
  const TownMap& map = town();
  REQUIRE(other.buildings().size() == map.buildings().size());
  REQUIRE(other.poles().size() == map.poles().size());
  REQUIRE(other.trees().size() == map.trees().size());
  for (std::size_t i = 0; i < map.buildings().size(); ++i) {
    REQUIRE(other.buildings()[i].box.footprint.centre == map.buildings()[i].box.footprint.centre);
    REQUIRE(other.buildings()[i].box.z_max_m == map.buildings()[i].box.z_max_m);
  }
  for (std::size_t i = 0; i < map.trees().size(); ++i) {
    REQUIRE(other.trees()[i].crown.centre == map.trees()[i].crown.centre);
  }
}

TEST_CASE("objects_near finds every object touching a footprint", "[world][furniture]") {
  const TownMap& map = town();
  const RoadLoop& road = map.road();
  std::mt19937 rng(3);
  std::array<ObjectRef, 128> near{};
  std::size_t touching = 0;
  for (int i = 0; i < 3000; ++i) {
    // Car-sized boxes anywhere from the lanes to behind the buildings.
    const double s = uniform(rng, 0.0, road.length_m());
    const Pose2 pose = road.pose_at(s);
    const OrientedBox2 box{road.offset_point(s, uniform(rng, -16.0, 16.0)), 2.35, 0.925,
                           pose.yaw_rad + uniform(rng, -1.0, 1.0)};
    const std::size_t n = map.objects_near(box, 0.0, near);
    REQUIRE(n <= near.size());
    const auto found = std::span<const ObjectRef>(near).first(n);
    const auto listed = [&](ObjectKind kind, std::size_t index) {
      const ObjectRef ref{kind, static_cast<std::uint32_t>(index)};
      return std::count(found.begin(), found.end(), ref);
    };
    for (std::size_t k = 0; k < map.buildings().size(); ++k) {
      if (!overlaps(map.buildings()[k].box.footprint, box)) continue;
      ++touching;
      REQUIRE(listed(ObjectKind::building, k) == 1);
    }
    for (std::size_t k = 0; k < map.poles().size(); ++k) {
      const Cylinder3& c = map.poles()[k].cylinder;
      if (!overlaps(box, Circle2{c.centre, c.radius_m})) continue;
      ++touching;
      REQUIRE(listed(ObjectKind::pole, k) == 1);
    }
    for (std::size_t k = 0; k < map.trees().size(); ++k) {
      if (!overlaps(box, map.trees()[k].footprint())) continue;
      ++touching;
      REQUIRE(listed(ObjectKind::tree, k) == 1);
    }
    // Each object at most once.
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) REQUIRE_FALSE(found[a] == found[b]);
    }
  }
  REQUIRE(touching > 100);  // the check was not vacuous
}

TEST_CASE("locations A-E", "[world][locations]") {
  const TownMap& map = town();
  const RoadLoop& road = map.road();
  REQUIRE_FALSE(map.location('Z').has_value());
  std::vector<Location> all;
  for (const char id : kLocationIds) {
    const auto location = map.location(id);
    REQUIRE(location.has_value());
    CAPTURE(id);
    REQUIRE(location->id == id);
    const RoadPiece& piece = road.pieces()[road.piece_index_at(location->s_m)];
    const double into_m = location->s_m - piece.start_s_m;
    const bool straight_location = id == 'A' || id == 'B' || id == 'C';
    REQUIRE(location->on_curve == !straight_location);
    REQUIRE(piece.is_arc == !straight_location);
    if (straight_location) {
      REQUIRE(into_m >= 60.0);  // a straight approach
      REQUIRE(piece.length_m - into_m >= 20.0);
    } else {
      REQUIRE(into_m >= 30.0);
      REQUIRE(piece.length_m - into_m >= 20.0);
      REQUIRE(location->curvature_per_m == Approx(piece.curvature_per_m));
    }
    const Pose2 lane = road.lane_pose(location->s_m, Lane::forward);
    REQUIRE(norm(location->lane_pose.position() - lane.position()) < 1e-12);
    REQUIRE(location->lane_pose.yaw_rad == lane.yaw_rad);
    all.push_back(*location);
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      REQUIRE(loop_distance(road, all[i].s_m, all[j].s_m) >= 100.0);
      REQUIRE(norm(all[i].lane_pose.position() - all[j].lane_pose.position()) >= 100.0);
    }
  }
}
