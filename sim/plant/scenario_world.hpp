#pragma once
// One replication of a scenario, set up as every closed-loop run sets it up: the draw (start,
// offsets, speed, lighting, noise) around a target speed, the simulator on the nominal town
// with the obstacle, and the autopilot (the trained policy's stand-in) in the ego lane.

#include <cstdint>

#include "sim/autopilot/autopilot.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/simulator/simulator.hpp"

namespace erm::sim {

struct ScenarioWorld {
  // The drawn speed offset applies around `target_speed_kmh` (Test 2 runs Test 1's draws at 30).
  // `vehicle`: the car's parameters, for the episode and the autopilot alike.
  ScenarioWorld(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication, double target_speed_kmh,
                const VehicleParams& vehicle = {}, const CameraConfig& camera = {});

  ScenarioDraw draw;
  Simulator simulator;
  Autopilot autopilot;
};

}  // namespace erm::sim
