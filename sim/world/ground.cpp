#include "sim/world/ground.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "sim/world/cross_section.hpp"

namespace erm::sim {

namespace xs = cross_section;

std::optional<GroundKind> uniform_ground_kind(double min_distance_m,
                                              double max_distance_m) noexcept {
  // The bands of ground_kind away from the centre line, as open intervals of the distance: a
  // range strictly inside one of them has that kind whichever side of a boundary ground_kind
  // puts the boundary itself.
  struct Band {
    double lo_m, hi_m;
    GroundKind kind;
  };
  constexpr double kFar = std::numeric_limits<double>::infinity();
  constexpr std::array<Band, 6> kBands{{
      {xs::kCentreLineHalfWidth_m, xs::kEdgeLineInner_m, GroundKind::lane},
      {xs::kEdgeLineInner_m, xs::kEdgeLineOuter_m, GroundKind::edge_marking},
      {xs::kEdgeLineOuter_m, xs::kCarriagewayHalfWidth_m, GroundKind::lane},  // the gutter
      {xs::kCarriagewayHalfWidth_m, xs::kKerbOuter_m, GroundKind::kerb},
      {xs::kKerbOuter_m, xs::kSidewalkOuter_m, GroundKind::sidewalk},
      {xs::kSidewalkOuter_m, kFar, GroundKind::verge},
  }};
  for (const Band& band : kBands) {
    if (min_distance_m > band.lo_m && max_distance_m < band.hi_m) return band.kind;
  }
  return std::nullopt;
}

GroundSample ground_sample(GroundKind kind) noexcept {
  // A table, not a switch: the renderer asks once per ground ray.
  static constexpr std::array<GroundSample, 6> kSamples{{
      {GroundKind::lane, kAsphaltColour, 0.0},
      {GroundKind::centre_marking, kMarkingColour, 0.0},
      {GroundKind::edge_marking, kMarkingColour, 0.0},
      {GroundKind::kerb, kKerbColour, xs::kKerbHeight_m},
      {GroundKind::sidewalk, kSidewalkColour, xs::kKerbHeight_m},
      {GroundKind::verge, kVergeColour, 0.0},
  }};
  const auto i = static_cast<std::size_t>(kind);
  return i < kSamples.size() ? kSamples[i] : kSamples.back();
}

GroundSample ground_at(const RoadLoop& road, Vec2 point) noexcept {
  const RoadFrame frame = road.locate(point);
  return ground_sample(ground_kind(frame.s_m, frame.lateral_m));
}

}  // namespace erm::sim
