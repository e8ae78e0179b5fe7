#pragma once
// The road's cross-section, as unsigned distances from the centreline (the road is symmetric):
//
//   |<- lane 3.5 ->|<- lane 3.5 ->|
//   verge | sidewalk | kerb | edge line . lane . centre dashes . lane . edge line | kerb | ...
//
// Every band below is measured outwards from the centreline; see sim/world/README.md.

namespace erm::sim::cross_section {

inline constexpr double kLaneWidth_m = 3.5;
inline constexpr double kLaneCentre_m = 0.5 * kLaneWidth_m;      // 1.75
inline constexpr double kCarriagewayHalfWidth_m = kLaneWidth_m;  // two lanes, one each side

// Dashed centre line: 0.12 m wide, 3 m dash then 6 m gap, phased from s = 0.
inline constexpr double kCentreLineHalfWidth_m = 0.06;
inline constexpr double kDashLength_m = 3.0;
inline constexpr double kDashPeriod_m = 9.0;

// Solid edge line 0.15 m wide, leaving a 0.10 m asphalt gutter before the kerb.
inline constexpr double kEdgeLineOuter_m = kCarriagewayHalfWidth_m - 0.10;  // 3.40
inline constexpr double kEdgeLineInner_m = kEdgeLineOuter_m - 0.15;         // 3.25

// Kerb stone 0.3 m wide, 0.15 m high; then the sidewalk, 2 m; then a grass verge to infinity.
inline constexpr double kKerbOuter_m = kCarriagewayHalfWidth_m + 0.30;  // 3.80
inline constexpr double kKerbHeight_m = 0.15;
inline constexpr double kSidewalkOuter_m = kKerbOuter_m + 2.0;  // 5.80

// Buildings stand at least 1 m behind the sidewalk.
inline constexpr double kBuildingMinSetback_m = kSidewalkOuter_m + 1.0;  // 6.80

}  // namespace erm::sim::cross_section
