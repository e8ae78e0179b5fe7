#pragma once
// What the ground looks like at a point: the band of the cross-section it falls in and the
// base colour the renderer shades (lighting and noise are the renderer's business).

#include "sim/geometry/vec.hpp"
#include "sim/world/colour.hpp"
#include "sim/world/road_loop.hpp"

namespace erm::sim {

enum class GroundKind { lane, centre_marking, edge_marking, kerb, sidewalk, verge };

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

GroundKind ground_kind(double s_m, double lateral_m) noexcept;
GroundSample ground_at(const RoadLoop& road, Vec2 point) noexcept;

}  // namespace erm::sim
