#pragma once
// The paper's random baseline as an episode controller: the autopilot drives until the manual
// trigger distance (along the lane, centre to centre); then, for 30 ticks, a uniformly random
// action; then the autopilot again.

#include <cstdint>

#include "sim/episode/run.hpp"

namespace erm::sim_tool {

sim::Controller random_at_trigger(double trigger_m, std::uint64_t seed);

}  // namespace erm::sim_tool
