#pragma once
// What an episode needs from a scenario file and its per-run draw, as plain geometry: the
// episode works on this, not on the file format, and its headers only forward-declare the
// scenario and the map (lighter includes for every user of the episode).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/geometry/ray.hpp"

namespace erm::sim {

struct Scenario;
struct ScenarioDraw;

// One primitive of the obstacle, in the obstacle's frame (x forward along +s, y left, origin at
// the centre of its footprint on the ground) or, once placed, in the world frame.
struct ObstacleBody {
  bool is_cylinder = false;
  Box3 box;            // when !is_cylinder
  Cylinder3 cylinder;  // when is_cylinder
  std::array<std::uint8_t, 3> colour_rgb{};
};

struct EpisodeSetup {
  int scenario_id = 0;
  std::string name;
  std::string obstacle_type;
  char location = 'A';
  std::vector<ObstacleBody> obstacle_parts;  // obstacle frame
  double obstacle_lateral_offset_m = 0.0;    // drawn: from the ego lane's centre, left positive
  double obstacle_yaw_rad = 0.0;             // against the road's +s direction, ccw
  double start_distance_m = 0.0;             // drawn: along the ego lane, ego centre to obstacle centre
  double target_speed_mps = 0.0;             // drawn: the autopilot's set speed and the initial speed
  double episode_s = 0.0;
  double manual_trigger_distance_m = 0.0;  // along the ego lane, centre to centre
};

EpisodeSetup make_setup(const Scenario& scenario, const ScenarioDraw& draw);

}  // namespace erm::sim
