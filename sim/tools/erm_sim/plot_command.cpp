// erm-sim plot: one run of a scenario (responder none or random) drawn from above as a PNG
// (sim/experiment/top_down_plot.hpp). For people: a run is easier to judge seen from above.

#include <iostream>
#include <string>

#include "runtime/host/cli/args.hpp"
#include "sim/experiment/top_down_plot.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/tools/erm_sim/scenario_run.hpp"

namespace erm::sim_tool {

int plot_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim plot", "Runs one scenario and draws it from above as a PNG.");
  declare_run_options(args);
  args.option("px-per-m", "K", "picture scale, pixels per metre", "8").required("out", "PNG", "output file");
  if (!args.parse(argc, argv, 2)) return 0;
  const int px_per_m = static_cast<int>(args.get_int("px-per-m", 1, 50));
  const ScenarioRun scenario_run = run_from_options(args);
  sim::TopDownRun run;
  run.scenario = &scenario_run.scenario;
  run.draw = scenario_run.draw;
  run.path = scenario_run.result.series;
  run.collided = scenario_run.result.outcome.collision.has_value();
  run.title = "SCENARIO " + std::to_string(scenario_run.scenario.id) + " " + scenario_run.responder + " SEED " +
              std::to_string(scenario_run.seed) + ": " + (scenario_run.result.outcome.success() ? "SUCCESS" : "COLLISION");
  const std::string size = sim::draw_top_down(args.get("out"), run, px_per_m);
  std::cout << args.get("out") << ": " << size << " px\n";
  return 0;
}

}  // namespace erm::sim_tool
