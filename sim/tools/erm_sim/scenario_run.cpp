#include "sim/tools/erm_sim/scenario_run.hpp"

#include <algorithm>

#include "hal/base/split_mix.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "sim/episode/episode.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

constexpr std::uint32_t kResponseTicks = 30;

// Latches the trigger, then draws kResponseTicks actions.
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

}  // namespace

void declare_run_options(cli::Args& args) {
  args.required("file", "FILE", "scenario file")
      .option("responder", "NAME", "none (the autopilot alone) | random", "none")
      .option("seed", "S", "seed of the scenario draw and of the random responder", "1");
}

ScenarioRun run_from_options(const cli::Args& args) {
  ScenarioRun run;
  run.responder = args.get("responder");
  if (run.responder != "none" && run.responder != "random") {
    throw cli::UsageError("--responder: expected none or random, got " + cli::quote(run.responder));
  }
  run.scenario = sim::load_scenario(args.get("file"));
  run.seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  run.draw = sim::draw(run.scenario, run.seed, 0);
  const sim::Controller controller =
      run.responder == "none"
          ? sim::Controller(sim::autopilot_only)
          : sim::Controller(RandomAtTrigger{run.scenario.manual_trigger_distance_m, base::SplitMix64(run.seed), 0});
  run.result = sim::run_scenario(sim::nominal_town(), run.scenario, run.draw, controller);
  return run;
}

std::string scenario_path(const std::string& text) {
  const bool number = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  return number ? "sim/scenarios/scenario_" + text + ".json" : text;
}

void write_outcome_fields(cli::JsonWriter& json, const sim::Scenario& s, const std::string& responder, std::uint64_t seed,
                          const sim::Outcome& o) {
  json.field("scenario", s.id).field("name", s.name).field("responder", responder);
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
  json.field("kerb_strike", o.first_kerb_strike_tick.has_value());
}

}  // namespace erm::sim_tool
