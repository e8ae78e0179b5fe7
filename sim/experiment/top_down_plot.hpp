#pragma once
// A run drawn from above: the road with its markings, buildings, trees, the obstacle, and the
// ego's path coloured by who drove (policy blue, responder orange), with a ring where it
// collided. For people: a run is easier to judge seen from above than read as numbers.

#include <string>
#include <vector>

#include "sim/episode/episode.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim {

struct TopDownRun {
  const Scenario* scenario = nullptr;
  ScenarioDraw draw;             // where the obstacle stood in this run
  std::vector<TickRecord> path;  // the episode's time series
  bool collided = false;
  std::string title;  // drawn in the top-left corner (upper case reads best)
};

// Writes the PNG (throws cli::InputError if it cannot); the window is the path and the
// scenario's location plus a 12 m margin. Returns the image size as "WxH".
std::string draw_top_down(const std::string& png_path, const TopDownRun& run, int px_per_m = 8);

}  // namespace erm::sim
