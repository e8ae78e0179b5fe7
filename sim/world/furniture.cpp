#include "sim/world/furniture.hpp"

#include <array>
#include <cmath>
#include <random>

#include "sim/world/cross_section.hpp"

namespace erm::sim {
namespace {

namespace xs = cross_section;

// --- What goes where (distances from the centreline) -------------------------------------
// Lamp posts 0.5 m behind the kerb, on the sidewalk.
constexpr double kPoleLateral_m = xs::kKerbOuter_m + 0.5;
constexpr double kPoleRadius_m = 0.12;
// Trees ~1.1-1.5 m into the verge; crowns narrow enough to stay clear of the kerb.
constexpr double kTreeLateralMin_m = xs::kSidewalkOuter_m + 1.1;
constexpr double kTreeLateralMax_m = xs::kSidewalkOuter_m + 1.5;
// Building fronts behind the tree crowns (7.3 + 2.3 < 9.8), well beyond the 1 m minimum.
constexpr double kBuildingFrontMin_m = 9.8;
constexpr double kBuildingFrontMax_m = 12.5;
// The sample spacing of the centreline used to check building clearance.
constexpr double kCentrelineSampleSpacing_m = 1.0;

// Greys, beiges, browns and muted pastels: nothing saturated (see is_obstacle_like).
constexpr std::array<Rgb, 13> kBuildingPalette{{
    {200, 196, 188},
    {150, 150, 150},
    {110, 108, 105},
    {214, 200, 170},
    {180, 150, 120},
    {140, 105, 80},
    {120, 90, 70},
    {190, 170, 185},
    {170, 190, 200},
    {200, 185, 150},
    {175, 185, 165},
    {225, 215, 200},
    {160, 130, 125},
}};
constexpr std::array<Rgb, 3> kPolePalette{{{95, 97, 100}, {60, 62, 64}, {130, 130, 125}}};
constexpr std::array<Rgb, 2> kTrunkPalette{{{92, 74, 58}, {80, 66, 54}}};
constexpr std::array<Rgb, 4> kCrownPalette{
    {{88, 104, 70}, {100, 112, 78}, {76, 92, 66}, {110, 108, 80}}};

// Uniform in [lo, hi): mt19937's output is fixed by the standard, unlike the distributions'.
class Draw {
 public:
  explicit Draw(std::uint32_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng_()) / 4294967296.0);
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <class T, std::size_t N>
  const T& pick(const std::array<T, N>& items) {
    return items[static_cast<std::size_t>(rng_() % N)];
  }

 private:
  std::mt19937 rng_;
};

bool circles_overlap(const Circle2& a, const Circle2& b) noexcept {
  return norm(a.centre - b.centre) <= a.radius_m + b.radius_m;
}

class Placer {
 public:
  Placer(const RoadLoop& road, Furniture& out) : road_(road), out_(out) {
    const auto n =
        static_cast<std::size_t>(std::ceil(road.length_m() / kCentrelineSampleSpacing_m));
    for (std::size_t k = 0; k < n; ++k) {
      centreline_.push_back(road.pose_at(road.length_m() * static_cast<double>(k) /
                                         static_cast<double>(n))
                                .position());
    }
    half_spacing_m_ = 0.5 * road.length_m() / static_cast<double>(n);
  }

  bool free(const Circle2& c) const {
    if (road_.locate(c.centre).distance_m - c.radius_m < xs::kKerbOuter_m) return false;
    for (const Building& b : out_.buildings) {
      if (overlaps(b.box.footprint, c)) return false;
    }
    for (const Pole& p : out_.poles) {
      if (circles_overlap({p.cylinder.centre, p.cylinder.radius_m}, c)) return false;
    }
    for (const Tree& t : out_.trees) {
      if (circles_overlap(t.footprint(), c)) return false;
    }
    return true;
  }

  bool free(const OrientedBox2& box) const {
    // Every centreline point is within half a spacing of a sample.
    for (const Vec2 p : centreline_) {
      if (distance(box, p) - half_spacing_m_ < xs::kBuildingMinSetback_m) return false;
    }
    for (const Building& b : out_.buildings) {
      if (overlaps(b.box.footprint, box)) return false;
    }
    for (const Pole& p : out_.poles) {
      if (overlaps(box, Circle2{p.cylinder.centre, p.cylinder.radius_m})) return false;
    }
    for (const Tree& t : out_.trees) {
      if (overlaps(box, t.footprint())) return false;
    }
    return true;
  }

 private:
  const RoadLoop& road_;
  Furniture& out_;
  std::vector<Vec2> centreline_;
  double half_spacing_m_ = 0.0;
};

// Arc length along the centreline that spans `length_m` at lateral offset `lateral_m`: more on
// the inside of a curve, less on the outside.
double centreline_step(const RoadLoop& road, double s_m, double lateral_m, double length_m) {
  return length_m / (1.0 - road.curvature_at(s_m) * lateral_m);
}

void place_poles(const RoadLoop& road, const Placer& placer, Draw& draw, double side,
                 Furniture& out) {
  for (double s = draw.uniform(0.0, 20.0); s < road.length_m(); s += draw.uniform(28.0, 45.0)) {
    const Vec2 centre = road.offset_point(s, side * kPoleLateral_m);
    if (!placer.free(Circle2{centre, kPoleRadius_m})) continue;
    out.poles.push_back(
        {{centre, kPoleRadius_m, 0.0, draw.uniform(6.5, 8.5)}, draw.pick(kPolePalette)});
  }
}

void place_trees(const RoadLoop& road, const Placer& placer, Draw& draw, double side,
                 Furniture& out) {
  for (double s = draw.uniform(0.0, 10.0); s < road.length_m(); s += draw.uniform(10.0, 24.0)) {
    if (draw.chance(0.35)) continue;  // gaps in the rows
    const double lateral_m = side * draw.uniform(kTreeLateralMin_m, kTreeLateralMax_m);
    const Vec2 centre = road.offset_point(s, lateral_m);
    const double trunk_top_m = draw.uniform(2.2, 3.0);
    const Tree tree{{centre, draw.uniform(0.15, 0.25), 0.0, trunk_top_m},
                    {centre, draw.uniform(1.5, 2.3), trunk_top_m - 0.4,
                     trunk_top_m + draw.uniform(2.0, 4.0)},
                    draw.pick(kTrunkPalette),
                    draw.pick(kCrownPalette)};
    if (!placer.free(tree.footprint())) continue;
    out.trees.push_back(tree);
  }
}

void place_buildings(const RoadLoop& road, const Placer& placer, Draw& draw, double side,
                     Furniture& out) {
  double s = draw.uniform(0.0, 10.0);
  while (s < road.length_m()) {
    double frontage_m = draw.uniform(10.0, 28.0);
    double depth_m = draw.uniform(8.0, 16.0);
    const double front_m = draw.uniform(kBuildingFrontMin_m, kBuildingFrontMax_m);
    const double storeys = std::floor(draw.uniform(2.0, 9.0));
    const double height_m = 3.1 * storeys + draw.uniform(0.3, 1.5);
    const Rgb colour = draw.pick(kBuildingPalette);
    // Shrink a building that does not fit (the inside of a tight curve) before giving up.
    bool placed = false;
    for (int attempt = 0; attempt < 3 && !placed; ++attempt) {
      const double mid_s = s + 0.5 * centreline_step(road, s, side * front_m, frontage_m);
      const Pose2 pose = road.pose_at(mid_s);
      const OrientedBox2 footprint{pose.to_world({0.0, side * (front_m + 0.5 * depth_m)}),
                                   0.5 * frontage_m, 0.5 * depth_m, pose.yaw_rad};
      if (placer.free(footprint)) {
        out.buildings.push_back({{footprint, 0.0, height_m}, colour});
        placed = true;
      } else {
        frontage_m *= 0.5;
        depth_m *= 0.8;
      }
    }
    const double gap_m = draw.chance(0.3) ? draw.uniform(8.0, 25.0) : draw.uniform(1.0, 4.0);
    s += centreline_step(road, s, side * front_m, (placed ? frontage_m : 0.0) + gap_m);
  }
}

}  // namespace

Furniture place_furniture(const RoadLoop& road, std::uint32_t seed) {
  Furniture out;
  Draw draw(seed);
  const Placer placer(road, out);
  // The smallest things first, so a building gives way to a lamp post, not the reverse.
  for (const double side : {-1.0, 1.0}) place_poles(road, placer, draw, side, out);
  for (const double side : {-1.0, 1.0}) place_trees(road, placer, draw, side, out);
  for (const double side : {-1.0, 1.0}) place_buildings(road, placer, draw, side, out);
  return out;
}

}  // namespace erm::sim
