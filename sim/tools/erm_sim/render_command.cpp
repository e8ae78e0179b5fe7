// erm-sim render: one camera frame, either of a scenario at a distance before its obstacle or
// of the nominal (obstacle-free) town from a bare pose.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hal/base/split_mix.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/png_io.hpp"
#include "sim/episode/episode.hpp"
#include "sim/render/frame_png.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/tools/erm_sim/approach.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

// --pose X,Y,HEADING_DEG: the rear axle in map metres (x east, y north) and the heading in
// degrees counter-clockwise from +x, as the scenario files' angles.
sim::Pose2 parse_pose(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::optional<double> v = cli::parse_double(item);
    if (!v) break;
    values.push_back(*v);
  }
  if (values.size() != 3 || std::count(text.begin(), text.end(), ',') != 2) {
    throw cli::UsageError("--pose: expected X,Y,HEADING_DEG (three numbers: metres, metres, degrees), got '" +
                          text + "'");
  }
  return {values[0], values[1], values[2] * std::numbers::pi / 180.0};
}

double uniform_in(base::SplitMix64& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

// A bare pose has no scenario draw: the lighting comes from the seed, over the nominal ranges
// of erm-sim dataset (sun 15-75 deg up at any azimuth, brightness 0.8-1.2, haze 0-0.2), and so
// does the noise stream.
hal::Image frame_at_pose(const sim::Pose2& pose, std::uint64_t seed) {
  base::SplitMix64 rng(seed);
  const double elevation = uniform_in(rng, 15.0, 75.0), azimuth = uniform_in(rng, 0.0, 360.0);
  const double brightness = uniform_in(rng, 0.8, 1.2), haze = uniform_in(rng, 0.0, 0.2);
  const std::uint64_t noise_seed = rng.next();
  sim::Renderer renderer{sim::CameraConfig{}};
  hal::Image frame;
  renderer.render(sim::nominal_town(), {}, pose, sim::make_lighting(elevation, azimuth, brightness, haze),
                  noise_seed, 0, frame);
  return frame;
}

}  // namespace

int render_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim render",
                 "Writes one 64x64 camera frame as a PNG, of either\n"
                 "  --scenario FILE: the scenario driven by the autopilot to a distance before its\n"
                 "    obstacle (along the lane, centre to centre; default: the manual trigger distance), or\n"
                 "  --pose X,Y,HEADING_DEG: the nominal town (no obstacle) from that rear-axle pose, map\n"
                 "    metres (x east, y north) and degrees counter-clockwise from +x; lighting and noise\n"
                 "    from --seed over the dataset's nominal ranges.");
  args.option("scenario", "FILE", "scenario file (sim/scenarios/scenario_N.json)")
      .option("pose", "X,Y,HEADING_DEG", "a bare pose on the nominal town instead of a scenario")
      .option("distance", "M", "with --scenario: distance to the obstacle, m (default: the trigger distance)")
      .option("seed", "S", "seed of the scenario draw or of the pose's lighting (and the noise)", "1")
      .option("scale", "K", "scale the picture up K times for people", "1")
      .required("out", "PNG", "output file");
  if (!args.parse(argc, argv, 2)) return 0;
  if (args.given("scenario") == args.given("pose")) {
    throw cli::UsageError("give exactly one of --scenario FILE and --pose X,Y,HEADING_DEG (see --help)");
  }
  if (args.given("pose") && args.given("distance")) {
    throw cli::UsageError("--distance: only with --scenario (a pose is already a place), got '" +
                          args.get("distance") + "'");
  }
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const int scale = static_cast<int>(args.get_int("scale", 1, 32));
  if (args.given("pose")) {
    const sim::Pose2 pose = parse_pose(args.get("pose"));
    cli::write_png(args.get("out"), cli::scale_nearest(sim::to_rgb_image(frame_at_pose(pose, seed)), scale));
    const sim::RoadFrame at = sim::nominal_town().road().locate(pose.position());
    std::cout << args.get("out") << ": pose " << pose.x_m << ", " << pose.y_m << ", "
              << pose.yaw_rad * 180.0 / std::numbers::pi << " deg (road s " << at.s_m << " m, lateral "
              << at.lateral_m << " m)\n";
    return 0;
  }
  const sim::Scenario scenario = sim::load_scenario(args.get("scenario"));
  const double distance = args.given("distance") ? args.get_double("distance") : scenario.manual_trigger_distance_m;
  const hal::Image frame = frame_at_distance(scenario, seed, distance);
  cli::write_png(args.get("out"), cli::scale_nearest(sim::to_rgb_image(frame), scale));
  std::cout << args.get("out") << ": scenario " << scenario.id << " (" << scenario.name << ") at " << distance << " m\n";
  return 0;
}

}  // namespace erm::sim_tool
