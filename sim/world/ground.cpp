#include "sim/world/ground.hpp"

#include <cmath>

#include "sim/world/cross_section.hpp"

namespace erm::sim {

namespace xs = cross_section;

GroundKind ground_kind(double s_m, double lateral_m) noexcept {
  const double d = std::abs(lateral_m);  // the road is symmetric
  if (d <= xs::kCentreLineHalfWidth_m) {
    const double phase = s_m - xs::kDashPeriod_m * std::floor(s_m / xs::kDashPeriod_m);
    return phase < xs::kDashLength_m ? GroundKind::centre_marking : GroundKind::lane;
  }
  if (d >= xs::kEdgeLineInner_m && d <= xs::kEdgeLineOuter_m) return GroundKind::edge_marking;
  if (d <= xs::kCarriagewayHalfWidth_m) return GroundKind::lane;
  if (d <= xs::kKerbOuter_m) return GroundKind::kerb;
  if (d <= xs::kSidewalkOuter_m) return GroundKind::sidewalk;
  return GroundKind::verge;
}

GroundSample ground_at(const RoadLoop& road, Vec2 point) noexcept {
  const RoadFrame frame = road.locate(point);
  switch (ground_kind(frame.s_m, frame.lateral_m)) {
    case GroundKind::lane: return {GroundKind::lane, kAsphaltColour, 0.0};
    case GroundKind::centre_marking: return {GroundKind::centre_marking, kMarkingColour, 0.0};
    case GroundKind::edge_marking: return {GroundKind::edge_marking, kMarkingColour, 0.0};
    case GroundKind::kerb: return {GroundKind::kerb, kKerbColour, xs::kKerbHeight_m};
    case GroundKind::sidewalk: return {GroundKind::sidewalk, kSidewalkColour, xs::kKerbHeight_m};
    case GroundKind::verge: break;
  }
  return {GroundKind::verge, kVergeColour, 0.0};
}

}  // namespace erm::sim
