#include "sim/episode/run.hpp"

#include "hal/base/split_mix.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim {

namespace {
RunResult drive(Episode& episode, const Controller& controller) {
  Autopilot autopilot(episode.road(), episode.model().params(), episode.lane(),
                      episode.target_speed_mps());
  while (!episode.done()) {
    const Command command = controller(episode, autopilot);
    episode.step(command.action, command.driver);
  }
  return {episode.outcome(), episode.series()};
}
}  // namespace

Command autopilot_only(const Episode& episode, Autopilot& autopilot) {
  return {autopilot.act(episode.vehicle()), Driver::policy};
}

RunResult run_episode(const TownMap& map, const EpisodeSetup& setup, const Controller& controller) {
  Episode episode(map, setup);
  return drive(episode, controller);
}

RunResult run_scenario(const TownMap& map, const Scenario& scenario, const ScenarioDraw& draw,
                       const Controller& controller) {
  return run_episode(map, make_setup(scenario, draw), controller);
}

RunResult run_nominal(const TownMap& map, std::uint64_t seed, double duration_s, Lane lane,
                      double target_speed_kmh) {
  base::SplitMix64 random(seed);
  NominalStart start;
  start.lane = lane;
  start.speed_mps = target_speed_kmh / 3.6;
  start.duration_s = duration_s;
  start.loop_fraction = random.uniform();
  Episode episode(map, start);
  return drive(episode, autopilot_only);
}

}  // namespace erm::sim
