#pragma once
// One scenario run as the `scenario` and `plot` subcommands make it: the options they share
// (--file, --responder none|random, --seed) and the run. The random responder is the paper's
// baseline: the autopilot drives to the manual trigger distance (along the lane, centre to
// centre), then a uniformly random action for 30 ticks, then the autopilot again.

#include <cstdint>
#include <string>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "sim/episode/run.hpp"
#include "sim/scenario/scenario.hpp"

namespace erm::sim_tool {

void declare_run_options(cli::Args& args);

struct ScenarioRun {
  sim::Scenario scenario;
  std::string responder;  // "none" or "random"
  std::uint64_t seed = 0;
  sim::ScenarioDraw draw;
  sim::RunResult result;
};

// Validates the options (cli::UsageError naming the option), loads the file, runs it.
ScenarioRun run_from_options(const cli::Args& args);

// --scenario's value: a number N is sim/scenarios/scenario_N.json, anything else a file.
std::string scenario_path(const std::string& text);

// A run's outcome as erm-sim scenario --json reports it (scenario, name, responder, seed,
// success, end, ticks, collision, at_trigger, min_clearance_m, kerb_strike), into the open object.
void write_outcome_fields(cli::JsonWriter& json, const sim::Scenario& s, const std::string& responder, std::uint64_t seed,
                          const sim::Outcome& o);

}  // namespace erm::sim_tool
