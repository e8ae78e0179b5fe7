#include "sim/tools/erm_sim/random_responder.hpp"

#include "hal/base/split_mix.hpp"
#include "sim/episode/episode.hpp"

namespace erm::sim_tool {
namespace {

constexpr std::uint32_t kResponseTicks = 30;

// Latches the trigger, then draws kResponseTicks actions.
struct RandomAtTrigger {
  double trigger_m;
  base::SplitMix64 rng;
  std::uint32_t responded = 0;

  sim::Command operator()(const sim::Episode& episode, sim::Autopilot& autopilot) {
    const bool triggered = responded > 0 || episode.obstacle_distance().along_lane_m <= trigger_m;
    if (!triggered || responded >= kResponseTicks) return sim::autopilot_only(episode, autopilot);
    ++responded;
    const double a1 = rng.uniform();
    return {hal::Action{a1, rng.uniform()}, sim::Driver::responder};
  }
};

}  // namespace

sim::Controller random_at_trigger(double trigger_m, std::uint64_t seed) {
  return RandomAtTrigger{trigger_m, base::SplitMix64(seed), 0};
}

}  // namespace erm::sim_tool
