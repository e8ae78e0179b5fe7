#include "sim/plant/scenario_world.hpp"

#include "sim/episode/episode_setup.hpp"
#include "sim/render/lighting.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {
namespace {

ScenarioDraw draw_at(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication, double target_speed_kmh) {
  ScenarioDraw d = sim::draw(scenario, seed, replication);
  d.speed_kmh = target_speed_kmh + d.speed_offset_kmh;
  return d;
}

}  // namespace

ScenarioWorld::ScenarioWorld(const Scenario& scenario, std::uint64_t seed, std::uint32_t replication,
                             double target_speed_kmh, const VehicleParams& vehicle, const CameraConfig& camera)
    : draw(draw_at(scenario, seed, replication, target_speed_kmh)),
      simulator(Episode(nominal_town(), make_setup(scenario, draw), vehicle), camera,
                make_lighting(draw.sun_elevation_deg, draw.sun_azimuth_deg, draw.brightness, draw.haze), draw.noise_seed),
      autopilot(nominal_town().road(), vehicle, Lane::forward, simulator.episode().target_speed_mps()) {}

}  // namespace erm::sim
