#pragma once
// Distances along a lane rather than the centreline: on a curve of curvature k the lane at
// lateral offset y (left positive) is (1 - k y) times as long as the centreline beside it. The
// scenario files measure start and trigger distances along the ego lane.

#include "sim/world/road_loop.hpp"

namespace erm::sim {

// Length along the lane at `lateral_m` from centreline position s_from forward (towards
// increasing s, wrapping round the loop) to s_to; in [0, lane length of the loop).
double lane_length_between(const RoadLoop& road, double s_from_m, double s_to_m,
                           double lateral_m) noexcept;

// The centreline position that lies `distance_m` (>= 0) along the lane at `lateral_m` behind
// s_to (towards decreasing s).
double s_behind(const RoadLoop& road, double s_to_m, double distance_m, double lateral_m) noexcept;

}  // namespace erm::sim
