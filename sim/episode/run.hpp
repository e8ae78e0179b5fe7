#pragma once
// Whole runs: a scenario with a pluggable controller, and the autopilot's nominal drive.

#include <cstdint>
#include <functional>
#include <vector>

#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"

namespace erm::sim {

struct Command {
  hal::Action action;
  Driver driver = Driver::policy;
};

// Called once per tick before the step. The autopilot is the policy under test (set to the
// episode's lane and target speed); a controller that hands over to a responder returns the
// responder's action with Driver::responder, which marks the trigger at the first such tick.
using Controller = std::function<Command(const Episode& episode, Autopilot& autopilot)>;

// The autopilot alone: the paper's no-action responder.
Command autopilot_only(const Episode& episode, Autopilot& autopilot);

struct RunResult {
  Outcome outcome;
  std::vector<TickRecord> series;
};

RunResult run_scenario(const TownMap& map, const Scenario& scenario, const ScenarioDraw& draw,
                       const Controller& controller = autopilot_only);
RunResult run_episode(const TownMap& map, const EpisodeSetup& setup,
                      const Controller& controller = autopilot_only);

// The autopilot alone for duration_s in `lane` at the target speed, from a start position drawn
// uniformly around the loop from `seed` (SplitMix64), the car already cruising.
RunResult run_nominal(const TownMap& map, std::uint64_t seed, double duration_s, Lane lane,
                      double target_speed_kmh);

}  // namespace erm::sim
