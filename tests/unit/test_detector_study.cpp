// The detector study's parts (sim/experiment/detector_study.hpp, detector_replay.hpp,
// drive_series.hpp): the replay against the supervisor in closed loop (its reference), the
// exact Poisson interval against tabled values, the baseline and the default's rule on worked
// inputs, and the series file.

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/model_io/observation_loader.hpp"
#include "sim/experiment/detector_study.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/scenario/scenario.hpp"

using erm::executive::DetectorSignal;

namespace {

const std::vector<erm::sim::Scenario>& suite() {
  static const auto s = erm::sim::load_suite(ERM_SCENARIO_DIR);
  return s;
}

erm::sim::DriveSeries synthetic_drive(char location, std::vector<double> errors, double s0 = 0.0) {
  erm::sim::DriveSeries d;
  d.location = location;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    erm::sim::SeriesTick t;
    t.error = t.corridor_error = errors[k];
    t.speed_mps = 5.5;
    t.route_s_m = s0 + 0.275 * static_cast<double>(k);
    t.bumper_gap_m = 50.0 - 0.275 * static_cast<double>(k);
    d.ticks.push_back(t);
  }
  return d;
}

}  // namespace

TEST_CASE("replay: the same responses as the supervisor in closed loop, for the paper's rule and the corridor's") {
  auto model = erm::model_io::load_observation_model(ERM_MODEL_PATH);
  struct Case {
    const char* candidate;
    double ule;  // < 0: the thresholds file's paper ULe of the scenario's location
  };
  const Case cases[] = {{"paper", -1.0}, {"corridor+persist3of3", 1.3}, {"median5", -1.0}};
  for (const int id : {1, 6})
    for (const Case& c : cases)
      for (const bool obstacle : {true, false}) {
        const auto& scenario = suite()[static_cast<std::size_t>(id - 1)];
        const auto* candidate = erm::sim::find_candidate(c.candidate);
        REQUIRE(candidate != nullptr);
        const double ule = c.ule > 0 ? c.ule : erm::sim::read_threshold(ERM_THRESHOLDS_PATH, scenario.location, "ule");
        const auto drive = erm::sim::record_drive(scenario, 1, 0, 20.0, obstacle, {}, *model);
        erm::sim::ReplaySetup setup;
        setup.rule = candidate->rule;
        setup.rule.ule = ule;
        setup.signal = candidate->signal;
        const auto replayed = erm::sim::replay(drive, setup);

        erm::sim::RunSpec spec;
        spec.scenario = &scenario;
        spec.seed = 1;
        spec.target_speed_kmh = 20.0;
        spec.ule = ule;
        spec.responder = "none";
        spec.camera_sees_obstacle = obstacle;
        spec.detector = erm::sim::closed_loop_setup(*candidate);
        std::vector<std::uint32_t> starts;
        std::uint32_t tick = 0;
        spec.on_tick = [&](const erm::executive::TickOutput& out, const erm::sim::Episode&) {
          if (out.response_step == 1 && tick < drive.ticks.size()) starts.push_back(tick);
          ++tick;
        };
        (void)erm::sim::run_closed_loop(spec, *model);
        CAPTURE(id, c.candidate, obstacle, ule);
        REQUIRE(replayed.fires == starts);
        if (obstacle) REQUIRE_FALSE(starts.empty());  // the comparison bites: there are responses
      }
}

TEST_CASE("rate estimate: the exact Poisson interval, against tabled values") {
  // Garwood's 95 % limits (e.g. Ulm 1990's table): k = 0: [0, 3.689]; 1: [0.0253, 5.572];
  // 10: [4.795, 18.39].
  const auto r0 = erm::sim::rate_estimate(0, 1.0);
  REQUIRE(r0.lo == 0.0);
  REQUIRE(r0.hi == Approx(3.6889).epsilon(1e-4));
  const auto r1 = erm::sim::rate_estimate(1, 1.0);
  REQUIRE(r1.lo == Approx(0.02532).epsilon(1e-3));
  REQUIRE(r1.hi == Approx(5.5716).epsilon(1e-4));
  const auto r10 = erm::sim::rate_estimate(10, 2.0);  // per hour: halved
  REQUIRE(r10.per_hour() == 5.0);
  REQUIRE(r10.lo == Approx(4.7954 / 2).epsilon(1e-4));
  REQUIRE(r10.hi == Approx(18.390 / 2).epsilon(1e-4));
}

TEST_CASE("nominal baselines: the median and spread of each metre of road, per location") {
  // Two drives over the same 10 m at A: e = 10 on the first 5 m, 30 on the rest (40 samples
  // per metre, so no bin falls back to the location's values).
  std::vector<erm::sim::DriveSeries> drives;
  for (int rep = 0; rep < 40; ++rep) {
    std::vector<double> e;
    for (int k = 0; k < 37; ++k) e.push_back(0.275 * k < 5.0 ? 10.0 + 0.01 * rep : 30.0 + 0.01 * rep);
    drives.push_back(synthetic_drive('A', e, 100.0));
  }
  const auto baselines = erm::sim::nominal_baselines(drives, DetectorSignal::whole_frame, 0.0);
  REQUIRE(baselines.size() == 1);
  const auto& b = baselines.at('A');
  REQUIRE(b.residual(10.2, 101.0).value() == Approx(0.0).margin(0.2));
  REQUIRE(b.residual(30.2, 108.0).value() == Approx(0.0).margin(0.2));
  // A value nominal at one place stands far out at the other.
  REQUIRE(b.residual(30.2, 101.0).value() > 10.0);
}

TEST_CASE("the product default: the most in-time detections among those at most 1 an hour") {
  auto result = [](const char* name, double rate, int in_time, int events, double hours) {
    erm::sim::CandidateResult r;
    r.candidate.name = name;
    erm::sim::StudyPoint p;
    p.target_per_hour = rate;
    p.selection.in_time = in_time;
    p.false_alarms = erm::sim::rate_estimate(events, hours);
    r.roc.push_back(p);
    return r;
  };
  const std::vector<erm::sim::CandidateResult> results{
      result("paper", 0.5, 10, 0, 10.0),   // quiet, rarely in time
      result("loud", 0.5, 170, 30, 10.0),  // 3 an hour: out
      result("good", 0.5, 150, 5, 10.0),   // 0.5 an hour
      result("tie", 0.5, 150, 2, 10.0),    // as good, later in the list: not chosen
      result("other-rate", 1.0, 175, 0, 10.0),
  };
  REQUIRE(erm::sim::choose_product_default(results, 0.5) == 2);
  REQUIRE(erm::sim::choose_product_default({results[1]}, 0.5) == -1);
}

TEST_CASE("series file: written and read back, a damaged one refused naming the file") {
  const auto dir = std::filesystem::temp_directory_path() / "erm_test_series";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "drives.series").string();
  std::vector<erm::sim::DriveSeries> drives{synthetic_drive('B', {1, 2, 3}), synthetic_drive('C', {4, 5})};
  drives[1].scenario_id = 7;
  drives[1].seed = 99;
  drives[1].obstacle_seen = false;
  erm::sim::write_series(path, drives);
  const auto back = erm::sim::read_series(path);
  REQUIRE(back.size() == 2);
  REQUIRE(back[1].scenario_id == 7);
  REQUIRE(back[1].seed == 99);
  REQUIRE_FALSE(back[1].obstacle_seen);
  REQUIRE(back[0].location == 'B');
  REQUIRE(back[0].ticks.size() == 3);
  REQUIRE(back[0].ticks[2].error == 3.0);
  REQUIRE(back[0].ticks[2].bumper_gap_m == drives[0].ticks[2].bumper_gap_m);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 8);
  try {
    (void)erm::sim::read_series(path);
    FAIL("a truncated file was read");
  } catch (const erm::cli::InputError& e) {
    REQUIRE(std::string(e.what()).find(path + ": truncated") == 0);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("the product default is one candidate of the study, and the firmware's preset is that candidate") {
  const auto* product = erm::sim::find_candidate(erm::sim::product_detector_name());
  REQUIRE(product != nullptr);
  erm::executive::SupervisorConfig c;
  const auto setup = erm::sim::closed_loop_setup(*product);
  c.detector = setup.rule;
  c.signal = setup.signal;
  REQUIRE(erm::executive::matches_preset(c, erm::executive::DetectorPreset::product));
  REQUIRE_FALSE(erm::executive::matches_preset(c, erm::executive::DetectorPreset::paper));
  const auto paper = erm::sim::closed_loop_setup(*erm::sim::find_candidate("paper"));
  c.detector = paper.rule;
  c.signal = paper.signal;
  REQUIRE(erm::executive::matches_preset(c, erm::executive::DetectorPreset::paper));
  // A baseline candidate cannot run in closed loop.
  REQUIRE_THROWS(erm::sim::closed_loop_setup(*erm::sim::find_candidate("baseline")));
}

TEST_CASE("the study: every rate's thresholds fall as the rate rises; the calibration check counts its own drives") {
  // Nominal drives at location A: e_t around 20 with noise; obstacle drives: a rise to 80.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(20.0, 2.0);
  auto nominal = [&](int n) {
    std::vector<erm::sim::DriveSeries> drives;
    for (int d = 0; d < n; ++d) {
      std::vector<double> e(200);
      for (double& x : e) x = std::max(0.0, noise(rng));
      drives.push_back(synthetic_drive('A', e));
    }
    return drives;
  };
  erm::sim::StudyDrives drives;
  drives.calibration = nominal(60);
  drives.evaluation = nominal(60);
  for (int d = 0; d < 5; ++d) {
    std::vector<double> e(180);
    for (std::size_t k = 0; k < e.size(); ++k) e[k] = 20.0 + (k > 100 ? 0.8 * static_cast<double>(k - 100) : 0.0);
    drives.selection.push_back(synthetic_drive('A', e));
  }
  drives.test1 = drives.selection;
  erm::sim::StudyConfig config;
  config.rates_per_hour = {0.5, 5.0, 50.0};
  config.product_rate_per_hour = 0.5;
  const std::vector<erm::sim::DetectorCandidate> candidates{*erm::sim::find_candidate("persist3of3")};
  const auto results = erm::sim::run_study(candidates, drives, config);
  REQUIRE(results.size() == 1);
  const auto& roc = results[0].roc;
  REQUIRE(roc.size() == 3);
  CHECK(roc[0].ule.at('A') > roc[1].ule.at('A'));
  CHECK(roc[1].ule.at('A') > roc[2].ule.at('A'));
  CHECK(roc[0].false_alarms.events <= roc[2].false_alarms.events);
  double hours = 0.0;
  for (const auto& d : drives.calibration) hours += d.hours();
  CHECK(results[0].calibration_check.hours == Approx(hours));
  CHECK(roc[0].selection.drives == 5);
}
