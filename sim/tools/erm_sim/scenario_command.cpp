// erm-sim scenario: one run of a scenario in-process: the autopilot alone, or with the random
// baseline from the manual trigger distance on (scenario_run.hpp).

#include <iostream>
#include <limits>
#include <string>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "sim/episode/episode.hpp"
#include "sim/episode/run.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/tools/erm_sim/scenario_run.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
int scenario_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim scenario", "Runs one scenario in-process and prints its outcome.");
  declare_run_options(args);
  args.flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const ScenarioRun run = run_from_options(args);
  const sim::Scenario& scenario = run.scenario;
  const std::string& responder = run.responder;
  const std::uint64_t seed = run.seed;
  const sim::Outcome& o = run.result.outcome;
  if (args.given("json")) {
    cli::JsonWriter json(std::cout);
    json.begin_object();
    write_outcome_fields(json, scenario, responder, seed, o);
    json.end_object();
    return 0;
  }
  std::cout << "scenario " << scenario.id << " (" << scenario.name << "), responder " << responder << ", seed "
            << seed << ": " << (o.success() ? "success" : "collision");
  if (o.collision) {
    std::cout << " with the " << sim::to_string(o.collision->with) << " at " << o.collision->speed_mps * 3.6
              << " km/h after " << o.collision->time_s << " s";
  }
  std::cout << "\n";
  return 0;
}

}  // namespace erm::sim_tool
