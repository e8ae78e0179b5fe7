#include "sim/tools/erm_sim/approach.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"
#include "sim/episode/episode_setup.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

// The episode keeps the obstacle as ObstacleBody; the renderer draws ObstaclePrimitive.
std::vector<sim::ObstaclePrimitive> primitives(const std::vector<sim::ObstacleBody>& parts) {
  std::vector<sim::ObstaclePrimitive> out;
  for (const auto& p : parts) {
    sim::ObstaclePrimitive q;
    q.shape = p.is_cylinder ? sim::ObstaclePrimitive::Shape::cylinder : sim::ObstaclePrimitive::Shape::box;
    q.box = p.box;
    q.cylinder = p.cylinder;
    q.rgb = p.colour_rgb;
    out.push_back(q);
  }
  return out;
}

}  // namespace

hal::Image frame_at_distance(const sim::Scenario& scenario, std::uint64_t seed, double distance_m) {
  const sim::ScenarioDraw d = sim::draw(scenario, seed, 0);
  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  sim::Episode episode(map, sim::make_setup(scenario, d), vehicle);
  sim::Autopilot autopilot(map.road(), vehicle, sim::Lane::forward, episode.target_speed_mps());
  while (episode.obstacle_distance().along_lane_m > distance_m) {
    if (episode.done()) {
      throw std::runtime_error(scenario.source + ": the run ended before " + std::to_string(distance_m) +
                               " m from the obstacle");
    }
    (void)episode.step(autopilot.act(episode.vehicle()));
  }
  sim::Renderer renderer{sim::CameraConfig{}};
  const auto obstacle = primitives(episode.obstacle_parts());
  hal::Image frame;
  renderer.render(map, obstacle, episode.vehicle().pose,
                  sim::make_lighting(d.sun_elevation_deg, d.sun_azimuth_deg, d.brightness, d.haze),
                  d.noise_seed, episode.tick(), frame);
  return frame;
}

}  // namespace erm::sim_tool
