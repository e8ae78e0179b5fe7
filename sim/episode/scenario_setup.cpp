// The only file of the episode module that sees sim/scenario (see episode_setup.hpp).
#include <cmath>
#include <numbers>
#include <type_traits>
#include <variant>

#include "sim/episode/episode_setup.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kKmhToMps = 1.0 / 3.6;

ObstacleBody to_body(const ObstaclePart& part) {
  ObstacleBody body;
  body.colour_rgb = {part.colour.r, part.colour.g, part.colour.b};
  const Vec2 base{part.offset_m.x, part.offset_m.y};
  std::visit(
      [&](const auto& shape) {
        if constexpr (std::is_same_v<std::decay_t<decltype(shape)>, BoxShape>) {
          body.box = {{base, 0.5 * shape.size_m.x, 0.5 * shape.size_m.y, 0.0},
                      part.offset_m.z,
                      part.offset_m.z + shape.size_m.z};
        } else {
          body.is_cylinder = true;
          body.cylinder = {base, shape.radius_m, part.offset_m.z, part.offset_m.z + shape.height_m};
        }
      },
      part.shape);
  return body;
}
}  // namespace

EpisodeSetup make_setup(const Scenario& scenario, const ScenarioDraw& draw) {
  EpisodeSetup setup;
  setup.scenario_id = scenario.id;
  setup.name = scenario.name;
  setup.obstacle_type = scenario.obstacle.type;
  setup.location = scenario.location;
  for (const ObstaclePart& part : scenario.obstacle.parts) setup.obstacle_parts.push_back(to_body(part));
  setup.obstacle_lateral_offset_m = draw.lateral_offset_m;
  setup.obstacle_yaw_rad = scenario.obstacle.yaw_deg * kDegToRad;
  setup.start_distance_m = draw.start_distance_m;
  setup.target_speed_mps = draw.speed_kmh * kKmhToMps;
  setup.episode_s = scenario.episode_s;
  setup.manual_trigger_distance_m = scenario.manual_trigger_distance_m;
  return setup;
}

}  // namespace erm::sim
