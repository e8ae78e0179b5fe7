#pragma once
// The five named places where scenarios put their obstacle: A, B, C on straights, D and E
// inside curves. Each is an arc length on the centreline, approached in the +s direction in
// the forward lane.

#include <array>
#include <optional>
#include <span>

#include "sim/geometry/pose.hpp"
#include "sim/world/road_loop.hpp"
#include "sim/world/town_layout.hpp"

namespace erm::sim {

inline constexpr std::array<char, 5> kLocationIds{'A', 'B', 'C', 'D', 'E'};

struct Location {
  char id = 'A';
  double s_m = 0.0;
  Pose2 lane_pose;  // centre of the forward lane there, facing +s
  bool on_curve = false;
  double curvature_per_m = 0.0;  // of the centreline; 0 on straights
};

std::array<Location, 5> make_locations(const RoadLoop& road,
                                       std::span<const town_layout::LocationSpec, 5> specs);

}  // namespace erm::sim
