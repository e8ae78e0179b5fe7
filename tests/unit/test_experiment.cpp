// The campaign's pieces: Wilson intervals against worked values, and closed-loop runs whose
// outcome physics decides (full brake at the manual trigger stops in time; no action
// collides; a detector that never fires never triggers).

#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>
#include <vector>

#include "runtime/host/cli/png_io.hpp"
#include "sim/experiment/campaign.hpp"
#include "sim/experiment/closed_loop.hpp"
#include "sim/experiment/objective_map.hpp"
#include "sim/experiment/report.hpp"
#include "sim/scenario/scenario.hpp"

using namespace erm;

namespace {

class ConstantError final : public sim::ErrorModel {
 public:
  explicit ConstantError(double e) : e_(e) {}
  base::Result<double> reconstruction_error(const hal::Image&) noexcept override { return e_; }

 private:
  double e_;
};

// e_t = the frame's mean pixel value: a model that sees what the camera sees, so frames with
// and without the obstacle give different errors.
class MeanPixel final : public sim::ErrorModel {
 public:
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept override {
    double sum = 0.0;
    for (const std::uint8_t v : frame.pixels) sum += v;
    return sum / static_cast<double>(frame.pixels.size());
  }
};

sim::Scenario scenario(int id) { return sim::load_scenario(std::string(ERM_SCENARIO_DIR) + "/scenario_" + std::to_string(id) + ".json"); }

}  // namespace

TEST_CASE("Wilson 95 % intervals", "[experiment]") {
  // Worked values (Wilson 1927; e.g. Newcombe 1998, table I): 8/10 -> 0.490..0.943, 0/10 -> 0..0.278.
  const auto a = sim::wilson_95(8, 10);
  CHECK(a.lo == Approx(0.4902).margin(5e-4));
  CHECK(a.hi == Approx(0.9433).margin(5e-4));
  const auto b = sim::wilson_95(0, 10);
  CHECK(b.lo == 0.0);
  CHECK(b.hi == Approx(0.2775).margin(5e-4));
  const auto c = sim::wilson_95(20, 20);
  CHECK(c.hi == 1.0);
  CHECK(c.lo == Approx(0.8389).margin(5e-4));
}

TEST_CASE("report: successes by the bumper gap at the first trigger, and how they ended", "[experiment]") {
  sim::CampaignConfig config;
  config.scenarios = {scenario(1)};
  config.responders = {"bo"};
  const auto run = [](bool triggered, double gap_m, bool success, const char* end, const char* hit = "") {
    sim::RunRecord r;
    r.scenario_id = 1;
    r.responder = "bo";
    r.triggered = triggered;
    r.at_trigger.bumper_gap_m = gap_m;
    r.success = success;
    r.end = end;
    r.collision_with = hit;
    return r;
  };
  // One run per band edge case: 1.9 m, exactly 2 m (the 2-4 band), 7.9 m, 25 m, never; and one
  // of each way a run ends (D4): into the obstacle, stopped in front, held up far short (braking
  // on false alarms until the episode's end), passed, into a building.
  const std::vector<sim::RunRecord> records = {
      run(true, 1.9, false, "collision", "obstacle"), run(true, 2.0, true, "stopped"), run(true, 7.9, false, "held_up"),
      run(true, 25.0, true, "passed"), run(false, 0.0, false, "collision", "building")};
  const auto markdown = [&](double speed_kmh) {
    config.test = *sim::test_at_speed_kmh(speed_kmh);
    std::ostringstream out;
    sim::write_markdown(out, config, sim::summarise(config, records), records);
    return out.str();
  };
  const std::string test1 = markdown(20.0);
  CHECK(test1.find("| responder | not triggered | < 2 m | 2–4 m | 4–8 m | 8–20 m | ≥ 20 m |") != std::string::npos);
  CHECK(test1.find("| bo | 0 / 1 | 0 / 1 | 1 / 1 | 0 / 1 | 0 / 0 | 1 / 1 |") != std::string::npos);
  // runs; stopped in front, passed, held up, hit the obstacle, hit something else, time elapsed
  CHECK(test1.find("| bo | 5 | 1 | 1 | 1 | 1 | 1 | 0 |") != std::string::npos);
  // The paper's Table 1 beside ours, as the scenario file has it (scenario 1: 80 and 10 % at 20
  // km/h, 82 and 5 % at 30), and its averages over the suite's one scenario.
  CHECK(test1.find(" | 80 | 10 |\n") != std::string::npos);
  CHECK(test1.find("| **80.0** | **10.0** |") != std::string::npos);
  // A manual trigger comes at one place: no gap table, but how the runs ended.
  const std::string test2 = markdown(30.0);
  CHECK(test2.find("not triggered") == std::string::npos);
  CHECK(test2.find("| bo | 5 | 1 | 1 | 1 | 1 | 1 | 0 |") != std::string::npos);
  CHECK(test2.find(" | 82 | 5 |\n") != std::string::npos);
}

TEST_CASE("report: the error-rate early in the response, by outcome", "[experiment]") {
  sim::CampaignConfig config;
  config.scenarios = {scenario(1)};
  config.responders = {"hold"};
  config.test = sim::PaperTest::test2;
  const auto run = [](bool success, std::vector<double> errors) {
    sim::RunRecord r;
    r.scenario_id = 1;
    r.responder = "hold";
    r.success = success;
    r.end = success ? "elapsed" : "collision";
    r.response_errors = std::move(errors);
    return r;
  };
  // Worked rates (e_k - e_1) / (k - 1), k = min(10, steps): a success rising by 20 per tick for 12
  // steps (only the first 10 count: 180 / 9 = 20); failures of 4 steps (30 / 3 = 10) and 3 steps
  // (-12 / 2 = -6); a 2-step response is too short to count.
  std::vector<double> rising(12);
  for (std::size_t i = 0; i < rising.size(); ++i) rising[i] = 100.0 + 20.0 * static_cast<double>(i) + (i >= 10 ? 500.0 : 0.0);
  const std::vector<sim::RunRecord> records = {run(true, rising), run(false, {50, 60, 70, 80}), run(false, {90, 84, 78}),
                                               run(false, {10, 99})};
  std::ostringstream out;
  sim::write_markdown(out, config, sim::summarise(config, records), records);
  // all {-6, 10, 20}: median 10, quartiles -6 + 0.5 * 16 = 2 and 10 + 0.5 * 10 = 15; failures
  // {-6, 10}: median 2, quartiles -6 + 0.25 * 16 = -2 and 6 (linear interpolation, as NumPy)
  CHECK(out.str().find("| hold | 25.0 | 10 (2–15), n = 3 | 20 (20–20), n = 1 | 2 (-2–6), n = 2 |") != std::string::npos);
  // A rate of -0.25 per tick prints as 0, not -0.
  const std::vector<sim::RunRecord> falling = {run(false, {10.0, 9.75, 9.5})};
  std::ostringstream out_falling;
  sim::write_markdown(out_falling, config, sim::summarise(config, falling), falling);
  CHECK(out_falling.str().find("| hold | 0.0 | 0 (0–0), n = 1 | – | 0 (0–0), n = 1 |") != std::string::npos);
}

TEST_CASE("objective study: the held actions, their success and early rate, the pick and the best", "[experiment]") {
  sim::CampaignConfig config;
  config.scenarios = {scenario(1)};
  config.responders = {"bo", "hold:0:0.5", "hold:0.5:0", "hold:1:1"};
  config.test = sim::PaperTest::test2;
  const auto run = [](const char* responder, bool success, double rate) {
    sim::RunRecord r;
    r.scenario_id = 1;
    r.responder = responder;
    r.success = success;
    r.end = success ? "elapsed" : "collision";
    r.response_errors = {100.0, 100.0 + rate, 100.0 + 2.0 * rate};
    return r;
  };
  // The lower the rate, the less the success: the objective picks hold:0:0.5 (rate 5, never
  // succeeds); hold:1:1 (rate 40) always succeeds.
  const std::vector<sim::RunRecord> records = {run("bo", false, 0.0), run("hold:0:0.5", false, 5.0),
                                               run("hold:0.5:0", true, 20.0), run("hold:0.5:0", false, 20.0),
                                               run("hold:1:1", true, 40.0)};
  const auto summary = sim::summarise(config, records);
  const auto held = sim::held_actions(summary, records);
  REQUIRE(held.size() == 3);
  CHECK(held[1].a1 == 0.5);
  CHECK(held[1].a2 == 0.0);
  CHECK(held[1].success_pct == 50.0);
  CHECK(held[1].early_rate_p50 == 20.0);
  CHECK(held[2].success_pct == 100.0);
  std::ostringstream out;
  sim::write_markdown(out, config, summary, records);
  CHECK(out.str().find("| hold:0.5:0 | 50.0 | 20 (20–20), n = 2 |") != std::string::npos);
  CHECK(sim::objective_pick(held).responder == "hold:0:0.5");
  CHECK(sim::most_successful(held).responder == "hold:1:1");
  CHECK(out.str().find("Among the 3 held actions the objective's pick (the lowest median early error-rate) is "
                       "hold:0:0.5: rate 5, success 0.0 %; the most successful is hold:1:1: success 100.0 %, rate 40.") !=
        std::string::npos);
}

TEST_CASE("objective study: held actions against the pick in the same draws", "[experiment]") {
  sim::CampaignConfig config;
  config.scenarios = {scenario(1)};
  config.responders = {"hold:0:0.5", "hold:0:0"};
  config.test = sim::PaperTest::test2;
  const auto run = [](const char* responder, std::uint32_t replication, bool success, double rate) {
    sim::RunRecord r;
    r.scenario_id = 1;
    r.responder = responder;
    r.replication = replication;
    r.success = success;
    r.end = success ? "elapsed" : "collision";
    r.response_errors = {100.0, 100.0 + rate, 100.0 + 2.0 * rate};
    return r;
  };
  // The pick, hold:0:0.5 (median rate 10), never succeeds. hold:0:0 succeeds in draws 0 and 1 at
  // rates 10 and 20, against the pick's 5 and 30 there: below it once (draw 1). Draw 2 fails at
  // 50 (pick 10). Draw 3 has no pick run and draw 4's pick response is too short: unpaired.
  sim::RunRecord too_short = run("hold:0:0.5", 4, false, 1.0);
  too_short.response_errors.resize(2);
  const std::vector<sim::RunRecord> records = {
      run("hold:0:0.5", 0, false, 5.0), run("hold:0:0.5", 1, false, 30.0), run("hold:0:0.5", 2, false, 10.0), too_short,
      run("hold:0:0", 0, true, 10.0), run("hold:0:0", 1, true, 20.0), run("hold:0:0", 2, false, 50.0),
      run("hold:0:0", 3, true, 1.0), run("hold:0:0", 4, true, 1.0)};
  const sim::PairedWithPick paired = sim::compare_in_same_draws(records, "hold:0:0", "hold:0:0.5");
  CHECK(paired.draws == 3);
  CHECK(paired.below == 1);
  CHECK(paired.successes == 2);
  CHECK(paired.successes_below == 1);

  const auto summary = sim::summarise(config, records);
  std::ostringstream md, json;
  sim::write_markdown(md, config, summary, records);
  CHECK(md.str().find("lower early error-rate than the pick (hold:0:0.5)") != std::string::npos);
  CHECK(md.str().find("| hold:0:0 | 80.0 | 3 | 1 | 2 | 1 |") != std::string::npos);
  sim::write_json(json, config, summary, records, 1.0);
  const std::string text = json.str();
  const std::size_t entry = text.find("\"paired_with_pick\"");
  REQUIRE(entry != std::string::npos);
  for (const char* field : {"\"responder\": \"hold:0:0\"", "\"shared_draws\": 3", "\"rate_below_pick\": 1",
                            "\"successes\": 2", "\"successes_below_pick\": 1"})
    CHECK(text.find(field, entry) != std::string::npos);
}

TEST_CASE("objective study: the obstacle's share of the early rate, paired run by run", "[experiment]") {
  sim::CampaignConfig config;
  config.scenarios = {scenario(1)};
  config.responders = {"hold:0:0.5", "hold:0:0"};
  config.test = sim::PaperTest::test2;
  const auto run = [](const char* responder, std::uint32_t replication, double rate) {
    sim::RunRecord r;
    r.scenario_id = 1;
    r.responder = responder;
    r.replication = replication;
    r.end = "collision";
    r.response_errors = {100.0, 100.0 + rate, 100.0 + 2.0 * rate};
    return r;
  };
  // Straight: seen 30, 40, 50 against unseen 0, 4, 2: shares 30, 36, 48. Steering: seen 80, 90
  // against unseen 70, 60: shares 10, 30. The third steering run's unseen response is too short
  // to count, so that pair is out: medians over the pairs that count.
  sim::RunRecord short_unseen = run("hold:0:0", 2, 1.0);
  short_unseen.response_errors.resize(2);
  const std::vector<sim::RunRecord> seen = {run("hold:0:0.5", 0, 30.0), run("hold:0:0.5", 1, 40.0),
                                            run("hold:0:0.5", 2, 50.0), run("hold:0:0", 0, 80.0),
                                            run("hold:0:0", 1, 90.0), run("hold:0:0", 2, 99.0)};
  const std::vector<sim::RunRecord> unseen = {run("hold:0:0.5", 0, 0.0), run("hold:0:0.5", 1, 4.0),
                                              run("hold:0:0.5", 2, 2.0), run("hold:0:0", 0, 70.0),
                                              run("hold:0:0", 1, 60.0), short_unseen};
  sim::CampaignSummary summary = sim::summarise(config, seen);
  summary.obstacle_shares = sim::obstacle_shares(summary, seen, unseen);
  REQUIRE(summary.obstacle_shares.size() == 2);
  const sim::ObstacleShare& straight = summary.obstacle_shares[0];
  CHECK(straight.responder == "hold:0:0.5");
  CHECK(straight.pairs == 3);
  CHECK(straight.seen_p50 == Approx(40.0));
  CHECK(straight.unseen_p50 == Approx(2.0));
  CHECK(straight.share_p50 == Approx(36.0));  // the median of the paired differences, not 40 - 2
  CHECK(straight.share_p25 == Approx(33.0));
  CHECK(straight.share_p75 == Approx(42.0));
  const sim::ObstacleShare& steer = summary.obstacle_shares[1];
  CHECK(steer.pairs == 2);
  CHECK(steer.share_p50 == Approx(20.0));

  std::ostringstream md, json;
  sim::write_markdown(md, config, summary, seen);
  CHECK(md.str().find("| hold:0:0.5 | 0.0 | 3 | 40 | 2 | 36 (33–42) |") != std::string::npos);
  sim::write_json(json, config, summary, seen, 1.0);
  const std::size_t entry = json.str().find("\"obstacle_share\"");
  REQUIRE(entry != std::string::npos);
  CHECK(json.str().find("\"share_p50\": 36", entry) != std::string::npos);

  // The map: two panels of the 1 x 2 action grid on one scale, 0 to 65 (steering's unseen rate,
  // the median of 70 and 60, is the highest value of both panels).
  const std::string png = (std::filesystem::temp_directory_path() / "erm_test_obstacle_share.png").string();
  const auto held = sim::held_actions(summary, seen);
  sim::draw_obstacle_share_map(png, held, summary.obstacle_shares);
  const cli::RgbImage map = cli::read_png(png);
  // Panels at x = 90 and 90 + (90 + 2 * 64 + 70) = 378, cells 64 px from y = 60; steering (a2 = 0)
  // is the first column, straight (a2 = 0.5) the second. A pixel in a cell, clear of its number:
  const auto channel = [&](int panel, int column, int c) {
    const int x = (panel == 0 ? 90 : 378) + 64 * column + 4, y = 64;
    return static_cast<int>(map.pixels[static_cast<std::size_t>((y * map.width + x) * 3 + c)]);
  };
  CHECK(channel(0, 0, 0) == 210);  // steering unseen, 65 of 65: full red (210, 40, 40)
  CHECK(channel(0, 0, 1) == 40);
  CHECK(channel(0, 1, 0) == 254);  // straight unseen, 2 of 65: almost white, 255 - 45 * 2 / 65
  CHECK(channel(0, 1, 1) == 248);  // 255 - 215 * 2 / 65
  CHECK(channel(1, 1, 0) == 230);  // straight's share, 36 of 65: 255 - 45 * 36 / 65
  CHECK(channel(1, 1, 1) == 136);  // 255 - 215 * 36 / 65
  CHECK_THROWS_AS(sim::draw_obstacle_share_map(png, held, {}), std::invalid_argument);

  // Lists that do not pair up are refused.
  CHECK_THROWS_AS(sim::obstacle_shares(summary, seen, {unseen.begin(), unseen.end() - 1}), std::invalid_argument);
  auto swapped = unseen;
  std::swap(swapped[0], swapped[1]);
  CHECK_THROWS_AS(sim::obstacle_shares(summary, seen, swapped), std::invalid_argument);
}

// The blind camera changes what the camera sees and nothing else: a held action drives the same
// path to the same end, the obstacle still there to hit, while the frames differ.
TEST_CASE("closed loop: with the camera blind to the obstacle the run is the same, the frames are not", "[experiment]") {
  const sim::Scenario s = scenario(1);
  MeanPixel model;
  sim::RunSpec spec;
  spec.scenario = &s;
  spec.target_speed_kmh = 30.0;
  spec.trigger = sim::TriggerMode::manual;
  spec.responder = "hold:1:0.5";  // full throttle, straight: into the obstacle
  const sim::RunRecord seen = sim::run_closed_loop(spec, model);
  spec.camera_sees_obstacle = false;
  const sim::RunRecord blind = sim::run_closed_loop(spec, model);
  CHECK(seen.collision_with == "obstacle");
  CHECK(blind.collision_with == "obstacle");
  CHECK(blind.ticks == seen.ticks);
  CHECK(blind.trigger_tick == seen.trigger_tick);
  CHECK(blind.collision_speed_mps == seen.collision_speed_mps);
  REQUIRE(blind.response_errors.size() == seen.response_errors.size());
  REQUIRE_FALSE(seen.response_errors.empty());
  // At 9 m the obstacle fills part of the view: the mean pixel differs at every response step.
  for (std::size_t k = 0; k < seen.response_errors.size(); ++k) CHECK(blind.response_errors[k] != seen.response_errors[k]);
}

// Scenario 1's manual trigger is 12 m centre to centre, a bumper gap of about 7.1 m. Full brake
// needs v * 0.2 s (the brake lag) + v^2 / (2 * 8 m/s^2): 3.0 m from 20 km/h, so the car stops
// about 4 m short within the 30 response ticks: under D4 a success at once. Under the first
// campaign's rule the run went on, the autopilot drove on (METHOD.md: control goes back to the
// policy) and hit the obstacle while pulling away, below its cruising speed. Without a response the car arrives at full speed.
TEST_CASE("closed loop: full brake at the manual trigger stops short: D4 ends it there", "[experiment]") {
  const sim::Scenario s = scenario(1);
  ConstantError model(10.0);
  sim::RunSpec spec;
  spec.scenario = &s;
  spec.target_speed_kmh = 20.0;
  spec.trigger = sim::TriggerMode::manual;
  spec.responder = "brake";
  const sim::RunRecord brake = sim::run_closed_loop(spec, model);
  CHECK(brake.triggered);
  CHECK(brake.responses == 1);
  CHECK(brake.at_trigger.along_lane_m <= s.manual_trigger_distance_m);
  CHECK(brake.at_trigger.along_lane_m > s.manual_trigger_distance_m - 0.5);  // within one tick at 20 km/h
  CHECK(brake.success);
  CHECK(brake.end == "stopped");
  CHECK(brake.min_clearance_m < 10.0);
  CHECK(brake.response_errors.size() < 30);  // the run ended at the standstill, inside the response

  spec.end_rule = sim::EndRule::first_campaign();
  const sim::RunRecord creeping = sim::run_closed_loop(spec, model);
  CHECK(creeping.response_errors.size() == 30);
  CHECK(creeping.collision_with == "obstacle");
  CHECK(creeping.collision_speed_mps < 0.9 * 20.0 / 3.6);  // pulling away again, not yet at cruise
  spec.end_rule = sim::EndRule::paper();

  spec.responder = "none";
  const sim::RunRecord none = sim::run_closed_loop(spec, model);
  CHECK(none.triggered);
  CHECK_FALSE(none.success);
  CHECK(none.collision_with == "obstacle");
  CHECK(none.collision_speed_mps > 5.0);
}

TEST_CASE("closed loop: a detector that never fires never triggers", "[experiment]") {
  const sim::Scenario s = scenario(4);
  ConstantError model(10.0);
  sim::RunSpec spec;
  spec.scenario = &s;
  spec.ule = 35.0;  // constant e_t = 10 never extrapolates above it
  spec.responder = "brake";
  const sim::RunRecord r = sim::run_closed_loop(spec, model);
  CHECK_FALSE(r.triggered);
  CHECK(r.responses == 0);
  CHECK_FALSE(r.success);
  CHECK_THROWS(sim::run_closed_loop([&] { auto x = spec; x.responder = "fly"; return x; }(), model));
}

// The swerve heuristic is a competent lane change: triggered 12 m out at 20 km/h it goes round
// every obstacle and never leaves the road (a too-short pursuit lookahead once sent it over
// the far kerb into the street furniture).
TEST_CASE("closed loop: the swerve goes round the obstacle and stays on the road", "[experiment]") {
  ConstantError model(10.0);
  int avoided = 0;
  for (int id = 1; id <= 9; ++id) {
    const sim::Scenario s = scenario(id);
    sim::RunSpec spec;
    spec.scenario = &s;
    spec.trigger = sim::TriggerMode::manual;
    spec.manual_trigger_distance_m = 12.0;
    spec.responder = "swerve";
    const sim::RunRecord r = sim::run_closed_loop(spec, model);
    INFO("scenario " << id << ": " << r.end << " " << r.collision_with);
    CHECK(r.triggered);
    CHECK((r.success || r.collision_with == "obstacle"));
    avoided += r.success ? 1 : 0;
  }
  CHECK(avoided >= 8);
}
