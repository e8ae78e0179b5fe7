#pragma once
// Drives a scenario's episode with the autopilot until the ego is a given distance (along the
// lane, centre to centre) from the obstacle, and renders the camera frame there: what the
// render and contact-sheet subcommands show.

#include <cstdint>

#include "hal/types/image.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim_tool {

// Throws std::runtime_error if the episode ends (a collision) before that distance.
hal::Image frame_at_distance(const sim::Scenario& scenario, std::uint64_t seed, double distance_m);

}  // namespace erm::sim_tool
