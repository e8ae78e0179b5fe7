#pragma once
// The simulator's responders: the firmware's registry (algorithms/bo/responder_registry.hpp)
// and, after it, the responders that need the simulated world, which the firmware cannot
// offer them:
//   swerve   pure pursuit into the adjacent lane at the policy's speed (swerve_responder.hpp)
// Every name the campaign, `erm-sim experiment` and its help accept comes from here.

#include "algorithms/bo/responder_registry.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"

namespace erm::sim {

// The world of one run, for the responders that read it. Both must outlive the responders
// made with it.
struct WorldContext final : bo::ResponderContext {
  WorldContext(const Episode& run_episode, const Autopilot& run_autopilot) noexcept
      : episode(run_episode), autopilot(run_autopilot) {}
  const Episode& episode;
  const Autopilot& autopilot;
};

// Its entries make a simulator-only responder only with a WorldContext (nullptr without one).
const bo::ResponderRegistry& responder_registry();

}  // namespace erm::sim
