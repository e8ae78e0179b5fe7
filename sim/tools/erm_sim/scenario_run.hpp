#pragma once
// One scenario run as the `scenario` and `plot` subcommands make it: the options they share
// (--file, --responder none|random, --seed) and the run. The random responder is the paper's
// baseline: the autopilot drives to the manual trigger distance (along the lane, centre to
// centre), then a uniformly random action for 30 ticks, then the autopilot again.

#include <cstdint>
#include <string>

#include "runtime/host/cli/args.hpp"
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

}  // namespace erm::sim_tool
