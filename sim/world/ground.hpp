#pragma once
// What the ground looks like at a point: the band of the cross-section it falls in and the
// base colour the renderer shades (lighting and noise are the renderer's business).

#include <cmath>
#include <optional>

#include "sim/geometry/vec.hpp"
#include "sim/world/colour.hpp"
#include "sim/world/cross_section.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

enum class GroundKind { lane,
                        centre_marking,
                        edge_marking,
                        kerb,
                        sidewalk,
                        verge };

struct GroundSample {
  GroundKind kind = GroundKind::verge;
  Rgb colour;
  double height_m = 0.0;  // the kerb stands 0.15 m proud; the renderer may treat it as flat
};

// Base colours of the bands: dark asphalt, white paint, light kerb stone, grey paving, a dull
// (unsaturated) grass so the verge never reads as a green obstacle.
inline constexpr Rgb kAsphaltColour{72, 72, 75};
inline constexpr Rgb kMarkingColour{228, 228, 220};
inline constexpr Rgb kKerbColour{168, 166, 160};
inline constexpr Rgb kSidewalkColour{142, 138, 132};
inline constexpr Rgb kVergeColour{104, 116, 86};

// The band at arc length s and lateral offset (left positive) from the centreline. Inline: the
// ground grid's per-ray path.
inline GroundKind ground_kind(double s_m, double lateral_m) noexcept {
  namespace xs = cross_section;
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
// The band every distance from the centreline in [min_distance_m, max_distance_m] falls in, if
// it is one and the same for all of them whatever s; otherwise (a band edge inside, or the
// dashed centre line, which depends on s) nothing. What the ground grid caches per cell.
std::optional<GroundKind> uniform_ground_kind(double min_distance_m,
                                              double max_distance_m) noexcept;
GroundSample ground_sample(GroundKind kind) noexcept;  // its colour and height
GroundSample ground_at(const RoadLoop& road, Vec2 point) noexcept;

}  // namespace erm::sim
