#pragma once
// A scenario's obstacle placed in the world: its parts as world-frame primitives.

#include <cstddef>
#include <span>

#include "sim/geometry/pose.hpp"
#include "sim/render/primitive.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim {

// `pose` is the obstacle's reference point (the centre of its footprint on the ground) and the
// world yaw of its x axis. Writes one primitive per part into `out` (kMaxObstacleParts is
// enough) and returns how many; parts beyond out.size() are dropped.
std::size_t obstacle_primitives(const Obstacle& obstacle, const Pose2& pose,
                                std::span<ObstaclePrimitive> out) noexcept;

}  // namespace erm::sim
