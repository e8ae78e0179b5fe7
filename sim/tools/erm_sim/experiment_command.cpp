// erm-sim experiment: the paper's campaign (METHOD.md section 7) for one test speed: the nine
// scenarios x responders x replications in closed loop with the VAE, the detector and each
// responder; prints Table 1's layout and writes every run as JSON, plus the Figure 3 analogue.

#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>

#include "algorithms/bo/responder_registry.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "sim/experiment/campaign.hpp"
#include "sim/experiment/closed_loop.hpp"
#include "sim/experiment/detector_study.hpp"
#include "sim/experiment/objective_map.hpp"
#include "sim/experiment/report.hpp"
#include "sim/experiment/responder_registry.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/experiment/top_down_plot.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace erm::sim_tool {
namespace {

// --responders' help: one line per entry of the simulator's registry.
std::string responders_help() {
  std::string help = "comma-separated names; e_t marks those the error steers:";
  for (const bo::ResponderEntry& entry : sim::responder_registry().entries()) {
    std::string name(entry.name);
    name.resize(std::max<std::size_t>(name.size() + 1, 12), ' ');
    help += "\n  " + name + (entry.reads_error ? "e_t  " : "     ") + std::string(entry.help);
  }
  return help + "\n";  // the default on a line of its own
}

// Re-runs replications 0 and 1 of the first scenario for each responder, keeping the path, and
// draws them from above: DIR/topdown_s<ID>_<responder>_r<R>.png.
void write_plots(const std::string& dir, const sim::CampaignConfig& config) {
  cli::prepare_output_directory(dir);
  const auto model = model_io::load_observation_model(config.model_path);
  const sim::Scenario& scenario = config.scenarios.front();
  for (const auto& responder : config.responders)
    for (int r = 0; r < std::min(2, sim::replications_of(config, scenario)); ++r) {
      sim::RunSpec spec = sim::run_spec(config, scenario, responder, r);
      spec.keep_path = true;
      const sim::RunRecord record = sim::run_closed_loop(spec, *model);
      sim::TopDownRun run;
      run.scenario = &scenario;
      run.draw = record.draw;
      run.path = record.path;
      run.collided = !record.collision_with.empty();
      run.title = "SCENARIO " + std::to_string(scenario.id) + " " + responder + " REP " + std::to_string(r) + ": " +
                  (record.success ? "SUCCESS" : "COLLISION " + record.collision_with);
      const std::string path = dir + "/topdown_s" + std::to_string(scenario.id) + "_" + responder + "_r" + std::to_string(r) + ".png";
      sim::draw_top_down(path, run);
      std::cout << "plot: " << path << "\n";
    }
}

}  // namespace

int experiment_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim experiment",
                 "Runs the paper's campaign for one test: every scenario of --suite x responder x\n"
                 "replication in closed loop (autopilot, camera, VAE, detector, responder for 30 ticks).\n"
                 "At 20 km/h the detector triggers (ULe per location); at 30 km/h the trigger is manual,\n"
                 "at each scenario's manual trigger distance, the same for every responder.");
  args.option("suite", "DIR", "scenario directory ('paper' = sim/scenarios)", "paper")
      .option("speed", "KMH", "20 (Test 1) or 30 (Test 2)", "20")
      .option("reps", "N", "replications per scenario and responder (0 = the paper's, Table D2)", "0")
      .option("responders", "LIST", responders_help(), "bo,random,none")
      .option("jobs", "J", "threads", "2")
      .option("seed", "S", "seed of the scenario draws and the responders", "1")
      .option("model", "MODEL", "the VAE: .ermq (int8, as the firmware) or .safetensors (float)",
              "runtime/models/vae.ermq")
      .option("thresholds", "FILE", "ULe per location", "runtime/models/vae.thresholds.json")
      .option("detector", "NAME", "the detector: product (the default, beyond the paper: docs/report/detector.md),\n"
                                  "paper (METHOD.md section 4, the reproduction) or a candidate of erm-sim\n"
                                  "detector-study; its ULe per location is the thresholds file's key ule_NAME\n"
                                  "(ule for paper)",
              "product")
      .option("ule-key", "KEY", "override the thresholds file's key, e.g. ule_detector (the paper rule's nominal maximum)")
      .option("first-action", "KIND", "GP-UCB's data-free first step: neutral, policy or random", "neutral")
      .option("length-scale", "L", "GP-UCB's kernel length-scale in both action components (where the\n"
                                   "MAP fit starts; fixed with bo-fixed)",
              "0.1")
      .option("smoothing-window", "W", "GP-UCB's moving-average window on e_t before the rate", "3")
      .option("hold-ticks", "H", "GP-UCB variant beyond METHOD.md: each action held H ticks, credited\n"
                                 "with the rate at the end of its hold (1 = the paper's)",
              "1")
      .option("manual-distance", "M", "Test 2's trigger distance, centre to centre along the lane, for every\n"
                                      "scenario (default: each scenario file's, 12 m in the paper suite, METHOD.md D5;\n"
                                      "9 and 15 m are its sensitivity study)")
      .option("end-rule", "RULE", "how a run ends: paper (METHOD.md D4: stopped within 10 m of the\n"
                                  "obstacle or passed it = success, still short of it at the end = held\n"
                                  "up) or first-campaign (a 1 s standstill anywhere or the episode's\n"
                                  "end = success)",
              "paper")
      .option("arming", "RULE", "when the detector may fire: steady (its window held steady driving under\n"
                                "the policy, runtime/executive/detector_arming.hpp) or window-full (the\n"
                                "first campaign's rule)",
              "steady")
      .flag("false-alarms", "nominal drives (Test 1 only): every scenario's approach with the camera\n"
                            "blind to the obstacle and no response; reports per scenario and location\n"
                            "the share of drives on which the detector fired (--reps: drives per\n"
                            "scenario, default 50)")
      .flag("camera-without-poles", "the camera leaves the lamp posts out of its frames (a study of what\n"
                                    "they do to the detector; the car still collides with them)")
      .option("actuators", "KIND", "typical (the car's lags and steering rate) or instant (none, and\n"
                                   "lock to lock in about a tick: a sensitivity study)",
              "typical")
      .flag("obstacle-share", "with --speed 30: also run every run with the camera blind to the\n"
                              "obstacle, and report what the obstacle adds to the early error-rate\n"
                              "(a study of the objective; twice the runs)")
      .option("obstacle-share-map", "PNG", "with --obstacle-share and hold:A1:A2 responders: the early\n"
                                           "error-rate with the obstacle unseen and the obstacle's share over\n"
                                           "the action square")
      .option("json", "OUT", "write the summary and every run as JSON")
      .option("markdown", "OUT", "write Table 1, the trigger distances and how the successes came as Markdown")
      .option("figure", "PNG", "write the Figure 3 analogue (scenario 1) here")
      .option("objective-map", "PNG", "with hold:A1:A2 responders: their success % and early error-rate\n"
                                      "over the action square")
      .option("plots", "DIR", "top-down plots of replications 0 and 1 of the first scenario per responder");
  if (!args.parse(argc, argv, 2)) return 0;
  // Every output path is tried before the campaign, so a bad one fails now, not after it.
  for (const char* output : {"json", "markdown", "figure", "objective-map", "obstacle-share-map"})
    if (args.given(output)) cli::check_output_path(args.get(output));
  if (args.given("plots")) cli::prepare_output_directory(args.get("plots"));

  sim::CampaignConfig config;
  const std::string suite = args.get("suite") == "paper" ? "sim/scenarios" : args.get("suite");
  config.scenarios = sim::load_suite(suite);
  const auto test = sim::test_at_speed_kmh(args.get_double("speed"));
  if (!test) throw cli::UsageError("--speed: must be 20 (Test 1) or 30 (Test 2), got " + cli::quote(args.get("speed")));
  config.test = *test;
  config.replications = static_cast<int>(args.get_int("reps", 0, 100'000));
  config.responders = cli::split_list(args.get("responders"));
  const bool false_alarm_study = args.given("false-alarms");
  if (false_alarm_study) {
    if (config.test != sim::PaperTest::test1) throw cli::UsageError("--false-alarms: needs --speed 20 (the detector triggers)");
    if (args.given("responders")) throw cli::UsageError("--false-alarms: drives without a response; drop --responders");
    config.responders = {"none"};
    config.camera_sees_obstacle = false;
    if (config.replications == 0) config.replications = 50;
  }
  for (const auto& r : config.responders)
    if (sim::responder_registry().find(r) == nullptr)
      throw cli::UsageError("--responders: unknown responder " + cli::quote(r) + " (" + sim::responder_registry().names() + ")");
  if (config.responders.empty()) throw cli::UsageError("--responders: empty list");
  const bool has_held = std::any_of(config.responders.begin(), config.responders.end(), [](const std::string& r) {
    hal::Action held;
    return bo::parse_held_action(r, held);
  });
  for (const char* map : {"objective-map", "obstacle-share-map"})
    if (args.given(map) && !has_held)
      throw cli::UsageError(std::string("--") + map + ": needs hold:A1:A2 responders, got '" + args.get("responders") + "'");
  config.jobs = static_cast<unsigned>(args.get_int("jobs", 1, 64));
  config.seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  config.model_path = args.get("model");
  const std::string first = args.get("first-action");
  if (first == "neutral") config.bo.first_action = bo::FirstAction::neutral;
  else if (first == "policy") config.bo.first_action = bo::FirstAction::policy;
  else if (first == "random") config.bo.first_action = bo::FirstAction::random;
  else throw cli::UsageError("--first-action: expected neutral, policy or random, got '" + first + "'");
  const double length_scale = args.get_double("length-scale");
  config.bo.gp.kernel.length_scales = {length_scale, length_scale};
  config.bo.smoothing.window = static_cast<std::size_t>(args.get_int("smoothing-window", 1, 30));
  config.bo.hold_ticks = static_cast<std::size_t>(args.get_int("hold-ticks", 1, 30));
  if (const char* problem = bo::validate(config.bo); *problem != '\0')
    throw cli::UsageError(std::string("--first-action/--length-scale/--smoothing-window/--hold-ticks: ") + problem);
  if (args.given("manual-distance")) {
    config.manual_trigger_distance_m = args.get_double("manual-distance");
    if (config.test != sim::PaperTest::test2 || !(config.manual_trigger_distance_m > 0.0 && config.manual_trigger_distance_m <= 60.0))
      throw cli::UsageError("--manual-distance: needs --speed 30 and a distance in (0, 60] m, got " + args.get("manual-distance"));
  }
  if (args.get("end-rule") == "first-campaign") config.end_rule = sim::EndRule::first_campaign();
  else if (args.get("end-rule") != "paper")
    throw cli::UsageError("--end-rule: expected paper or first-campaign, got '" + args.get("end-rule") + "'");
  config.camera_sees_poles = !args.given("camera-without-poles");
  if (args.get("arming") == "window-full") config.arming.require_steady = false;
  else if (args.get("arming") != "steady")
    throw cli::UsageError("--arming: expected steady or window-full, got '" + args.get("arming") + "'");
  if (args.get("actuators") == "instant") config.vehicle = sim::with_instant_actuators(config.vehicle);
  else if (args.get("actuators") != "typical")
    throw cli::UsageError("--actuators: expected typical or instant, got '" + args.get("actuators") + "'");
  const bool obstacle_share = args.given("obstacle-share");
  if (obstacle_share && config.test != sim::PaperTest::test2)
    throw cli::UsageError("--obstacle-share: needs --speed 30 (a manual trigger, the same with and without the obstacle)");
  if (args.given("obstacle-share-map") && !obstacle_share)
    throw cli::UsageError("--obstacle-share-map: needs --obstacle-share");
  const std::string detector = args.get("detector");
  const sim::DetectorCandidate* candidate = sim::find_candidate(detector == "product" ? sim::product_detector_name() : detector);
  if (candidate == nullptr)
    throw cli::UsageError("--detector: expected product, paper or a candidate of detector-study, got " + cli::quote(detector));
  config.detector = sim::closed_loop_setup(*candidate);
  const std::string ule_key = args.given("ule-key") ? args.get("ule-key") : detector == "paper" ? "ule"
                                                                                                : "ule_" + detector;
  config.detector_name = detector;
  if (config.test == sim::PaperTest::test1) config.ule = sim::read_thresholds(args.get("thresholds"), ule_key);

  std::size_t total = 0;
  for (const auto& s : config.scenarios) total += static_cast<std::size_t>(sim::replications_of(config, s)) * config.responders.size();
  cli::ProgressBar bar("experiment " + args.get("speed") + " km/h", obstacle_share ? 2 * total : total);
  const auto start = std::chrono::steady_clock::now();
  const auto records = sim::run_campaign(config, [&](std::size_t done, std::size_t) { bar.update(done); });
  std::vector<sim::RunRecord> unseen;
  if (obstacle_share) {
    sim::CampaignConfig blind = config;
    blind.camera_sees_obstacle = false;
    unseen = sim::run_campaign(blind, [&](std::size_t done, std::size_t) { bar.update(total + done); });
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.finish();

  sim::CampaignSummary summary = sim::summarise(config, records);
  if (obstacle_share) summary.obstacle_shares = sim::obstacle_shares(summary, records, unseen);
  if (false_alarm_study) {
    summary.false_alarms = sim::false_alarms(config, records);
    sim::print_false_alarms(std::cout, summary.false_alarms);
  } else {
    sim::print_table(std::cout, config, summary, records);
  }
  std::cout << records.size() + unseen.size() << " runs in " << wall_s << " s\n";
  if (args.given("json")) {
    cli::AtomicOutput out(args.get("json"));
    sim::write_json(out, config, summary, records, wall_s);
    out.commit();
  }
  if (args.given("markdown")) {
    cli::AtomicOutput out(args.get("markdown"));
    sim::write_markdown(out, config, summary, records);
    out.commit();
  }
  if (args.given("figure")) sim::draw_response_figure(args.get("figure"), config.scenarios.front().id, config, records);
  const std::vector<sim::HeldAction> held = sim::held_actions(summary, records);
  if (args.given("objective-map")) sim::draw_objective_map(args.get("objective-map"), held);
  if (args.given("obstacle-share-map"))
    sim::draw_obstacle_share_map(args.get("obstacle-share-map"), held, summary.obstacle_shares);
  if (args.given("plots")) write_plots(args.get("plots"), config);
  return 0;
}

}  // namespace erm::sim_tool
