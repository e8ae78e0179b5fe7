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
namespace {

void print_json(const sim::Scenario& s, const std::string& responder, std::uint64_t seed, const sim::Outcome& o) {
  cli::JsonWriter json(std::cout);
  json.begin_object().field("scenario", s.id).field("name", s.name).field("responder", responder);
  json.field("seed", seed).field("success", o.success()).field("end", sim::to_string(o.end));
  json.field("ticks", static_cast<std::uint64_t>(o.ticks));
  json.key("collision");
  if (o.collision) {
    json.begin_object().field("with", sim::to_string(o.collision->with)).field("time_s", o.collision->time_s);
    json.field("speed_kmh", o.collision->speed_mps * 3.6).end_object();
  } else {
    json.null();
  }
  json.key("at_trigger");
  if (o.at_trigger) {
    json.begin_object().field("centre_m", o.at_trigger->centre_m).field("bumper_gap_m", o.at_trigger->bumper_gap_m);
    json.end_object();
  } else {
    json.null();
  }
  json.field("min_clearance_m", o.min_clearance_m);
  json.field("kerb_strike", o.first_kerb_strike_tick.has_value()).end_object();
}

}  // namespace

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
    print_json(scenario, responder, seed, o);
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
