// erm-sim render: one camera frame of a scenario, at a distance before its obstacle.

#include <iostream>

#include "runtime/cli/args.hpp"
#include "runtime/cli/png_io.hpp"
#include "sim/render/frame_png.hpp"
#include "sim/tools/erm_sim/approach.hpp"
#include "sim/tools/erm_sim/commands.hpp"

namespace erm::sim_tool {

int render_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim render",
                 "Drives a scenario with the autopilot to a distance before its obstacle (along the\n"
                 "lane, centre to centre; default: the manual trigger distance) and writes the 64x64\n"
                 "camera frame there as a PNG.");
  args.required("scenario", "FILE", "scenario file (sim/scenarios/scenario_N.json)")
      .option("distance", "M", "distance to the obstacle, m (default: the scenario's trigger distance)")
      .option("seed", "S", "seed of the scenario draw (lighting, offsets, noise)", "1")
      .option("scale", "K", "scale the picture up K times for people", "1")
      .required("out", "PNG", "output file");
  if (!args.parse(argc, argv, 2)) return 0;
  const sim::Scenario scenario = sim::load_scenario(args.get("scenario"));
  const double distance = args.given("distance") ? args.get_double("distance") : scenario.manual_trigger_distance_m;
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const int scale = static_cast<int>(args.get_int("scale", 1, 32));
  const hal::Image frame = frame_at_distance(scenario, seed, distance);
  cli::write_png(args.get("out"), cli::scale_nearest(sim::to_rgb_image(frame), scale));
  std::cout << args.get("out") << ": scenario " << scenario.id << " (" << scenario.name << ") at " << distance << " m\n";
  return 0;
}

}  // namespace erm::sim_tool
