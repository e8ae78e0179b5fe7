// erm-sim scenario: one run of a scenario in-process. The autopilot drives; with the random
// responder, from the manual trigger distance on, a uniformly random action is applied at
// each of the next 30 ticks (METHOD.md section 7's baseline), then the autopilot drives again.

#include <iostream>
#include <limits>
#include <string>

#include "hal/base/split_mix.hpp"
#include "runtime/cli/args.hpp"
#include "runtime/cli/json_writer.hpp"
#include "sim/episode/episode.hpp"
#include "sim/episode/run.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

constexpr std::uint32_t kResponseTicks = 30;

// The random baseline as a controller: latches the trigger, then draws 30 actions.
struct RandomAtTrigger {
  double trigger_m;
  base::SplitMix64 rng;
  std::uint32_t responded = 0;

  sim::Command operator()(const sim::Episode& episode, sim::Autopilot& autopilot) {
    const bool triggered = responded > 0 || episode.obstacle_distance().along_lane_m <= trigger_m;
    if (!triggered || responded >= kResponseTicks) return sim::autopilot_only(episode, autopilot);
    ++responded;
    const double a1 = rng.uniform();
    return {hal::Action{a1, rng.uniform()}, sim::Driver::responder};
  }
};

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
  args.required("file", "FILE", "scenario file")
      .option("responder", "NAME", "none (the autopilot alone) | random", "none")
      .option("seed", "S", "seed of the scenario draw and of the random responder", "1")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const std::string responder = args.get("responder");
  if (responder != "none" && responder != "random") {
    throw cli::UsageError("--responder: expected none or random, got '" + responder + "'");
  }
  const sim::Scenario scenario = sim::load_scenario(args.get("file"));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const sim::ScenarioDraw d = sim::draw(scenario, seed, 0);
  const sim::RunResult run =
      responder == "none"
          ? sim::run_scenario(sim::nominal_town(), scenario, d)
          : sim::run_scenario(sim::nominal_town(), scenario, d,
                              RandomAtTrigger{scenario.manual_trigger_distance_m, base::SplitMix64(seed), 0});
  const sim::Outcome& o = run.outcome;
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
