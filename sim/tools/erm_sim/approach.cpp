#include "sim/tools/erm_sim/approach.hpp"

#include <stdexcept>
#include <string>

#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"
#include "sim/episode/episode_setup.hpp"
#include "sim/render/lighting.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {

hal::Image frame_at_distance(const sim::Scenario& scenario, std::uint64_t seed, double distance_m) {
  const sim::ScenarioDraw d = sim::draw(scenario, seed, 0);
  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  sim::Simulator simulator(sim::Episode(map, sim::make_setup(scenario, d), vehicle), sim::CameraConfig{},
                           sim::make_lighting(d.sun_elevation_deg, d.sun_azimuth_deg, d.brightness, d.haze),
                           d.noise_seed);
  sim::Episode& episode = simulator.episode();
  sim::Autopilot autopilot(map.road(), vehicle, sim::Lane::forward, episode.target_speed_mps());
  // Only the frame at the distance is wanted: the approach steps the episode without rendering.
  while (episode.obstacle_distance().along_lane_m > distance_m) {
    if (episode.done()) {
      throw std::runtime_error(scenario.source + ": the run ended before " + std::to_string(distance_m) +
                               " m from the obstacle");
    }
    (void)episode.step(autopilot.act(episode.vehicle()));
  }
  hal::Image frame;
  simulator.render(frame);
  return frame;
}

}  // namespace erm::sim_tool
