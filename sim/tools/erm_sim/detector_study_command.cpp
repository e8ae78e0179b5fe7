// erm-sim detector-study: which detector a vehicle can live with (issue 28). Records four sets of
// drives with the VAE -- nominal drives for calibration (one seed), nominal drives for
// evaluation (another), obstacle drives that choose the product default (a third) and Test 1's
// own obstacle drives (its seed) -- then calibrates every candidate detector on the first set
// alone to a rate of false alarms per hour, sweeps that rate for each candidate's ROC, measures
// each point on the other sets, and names the product default by the rule stated in
// detector_study.hpp. Writes the study as JSON and Markdown, and the ROC as a PNG.

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "algorithms/calibration/mle_fit.hpp"
#include "algorithms/calibration/threshold.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/chart.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "sim/experiment/detector_study.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

struct DriveSet {
  const char* name;
  std::uint64_t seed;
  int per_scenario;
  bool obstacle_seen;
  bool poles_seen = true;
};

// One set: from the cache when it holds this set's drives, else recorded (and cached).
std::vector<sim::DriveSeries> drive_set(const DriveSet& set, const std::vector<sim::Scenario>& scenarios,
                                        const std::string& cache, const std::string& model, unsigned jobs) {
  std::ostringstream key;
  key << cache << "/" << set.name << "_seed" << set.seed << "_n" << set.per_scenario << ".series";
  const std::string path = key.str();
  if (!cache.empty() && std::filesystem::exists(path)) {
    auto drives = sim::read_series(path);
    if (drives.size() == scenarios.size() * static_cast<std::size_t>(set.per_scenario)) {
      std::cout << set.name << ": " << drives.size() << " drives from " << path << "\n";
      return drives;
    }
  }
  sim::DriveSetup setup;
  setup.scenarios = scenarios;
  setup.drives_per_scenario = set.per_scenario;
  setup.seed = set.seed;
  setup.obstacle_seen = set.obstacle_seen;
  setup.poles_seen = set.poles_seen;
  setup.model_path = model;
  setup.jobs = jobs;
  cli::ProgressBar bar(std::string("drives: ") + set.name, scenarios.size() * static_cast<std::size_t>(set.per_scenario));
  auto drives = sim::record_drives(setup, [&](std::size_t done, std::size_t) { bar.update(done); });
  bar.finish();
  if (!cache.empty()) {
    std::filesystem::create_directories(cache);
    sim::write_series(path, drives);
  }
  return drives;
}

double hours_of(const std::vector<sim::DriveSeries>& drives) {
  double h = 0.0;
  for (const auto& d : drives) h += d.hours();
  return h;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string rate_text(const sim::RateEstimate& r) {
  return fixed(r.per_hour(), 1) + " (" + fixed(r.lo, 1) + "–" + fixed(r.hi, 1) + ")";
}

void print_table(std::ostream& out, const std::vector<sim::CandidateResult>& results, double product_rate) {
  out << std::left << std::setw(40) << "candidate at " + fixed(product_rate, 2) + " /h" << std::right << std::setw(22)
      << "false alarms /h" << std::setw(10) << "4-20 m" << std::setw(10) << ">= 20 m" << std::setw(8) << "< 4 m" << std::setw(8)
      << "never" << std::setw(12) << "Test 1 4-20"
      << "\n";
  for (const auto& r : results)
    for (const auto& p : r.roc) {
      if (p.target_per_hour != product_rate) continue;
      out << std::left << std::setw(40) << r.candidate.name << std::right << std::setw(22) << rate_text(p.false_alarms)
          << std::setw(9) << fixed(p.selection.in_time_pct(), 1) << "%" << std::setw(10) << p.selection.far << std::setw(8)
          << p.selection.late << std::setw(8) << p.selection.never << std::setw(11) << fixed(p.test1.in_time_pct(), 1) << "%\n";
    }
  for (const auto& r : results)
    for (const auto& p : r.paper_points)
      out << std::left << std::setw(40) << r.candidate.name + " (thresholds file)" << std::right << std::setw(22)
          << rate_text(p.false_alarms) << std::setw(9) << fixed(p.selection.in_time_pct(), 1) << "%" << std::setw(10)
          << p.selection.far << std::setw(8) << p.selection.late << std::setw(8) << p.selection.never << std::setw(11)
          << fixed(p.test1.in_time_pct(), 1) << "%\n";
}

// What the lamp posts do to the paper's rule (the campaign report's earlier "5.1 % without
// posts" kept the with-post thresholds): nominal drives with the posts left out of the frames,
// the paper's ULe re-fitted on such drives by the paper's own recipe (Burr III, rho = 0.995,
// per location, on the calibration seed), the share of evaluation drives that fire.
struct PostsCheck {
  double with_posts_pct = 0.0;              // evaluation drives (posts drawn), the file's ULe
  double without_posts_same_ule_pct = 0.0;  // posts left out, the with-post ULe
  double without_posts_refit_pct = 0.0;     // posts left out, ULe re-fitted without them
  std::map<char, double> refit_ule;
  int drives = 0;
};

double fired_pct(const std::vector<sim::DriveSeries>& drives, const std::map<char, double>& ule) {
  const sim::DetectorCandidate& paper = *sim::find_candidate("paper");
  int fired = 0;
  for (const auto& d : drives) {
    sim::ReplaySetup setup;
    setup.rule = paper.rule;
    setup.rule.ule = ule.at(d.location);
    fired += sim::replay(d, setup).fires.empty() ? 0 : 1;
  }
  return drives.empty() ? 0.0 : 100.0 * fired / static_cast<double>(drives.size());
}

PostsCheck posts_check(const std::vector<sim::DriveSeries>& with_posts, const std::vector<sim::DriveSeries>& calibration_np,
                       const std::vector<sim::DriveSeries>& evaluation_np, const std::map<char, double>& paper_ule) {
  PostsCheck c;
  std::map<char, std::vector<double>> errors;
  for (const auto& d : calibration_np)
    for (const auto& t : d.ticks) errors[d.location].push_back(t.error);
  for (const auto& [location, sample] : errors) {
    const auto fit = calibration::fit(calibration::Distribution::burr3, sample);
    if (!fit) throw std::runtime_error(std::string("posts check, location ") + location + ": " + fit.error());
    c.refit_ule[location] = calibration::quantile(fit.value(), 0.995).value();
  }
  c.with_posts_pct = fired_pct(with_posts, paper_ule);
  c.without_posts_same_ule_pct = fired_pct(evaluation_np, paper_ule);
  c.without_posts_refit_pct = fired_pct(evaluation_np, c.refit_ule);
  c.drives = static_cast<int>(evaluation_np.size());
  return c;
}

void write_point(cli::JsonWriter& j, const sim::StudyPoint& p) {
  j.begin_object();
  j.field("target_per_hour", p.target_per_hour);
  j.key("ule").begin_object();
  for (const auto& [l, u] : p.ule) j.field(std::string(1, l), u);
  j.end_object();
  j.key("false_alarms").begin_object();
  j.field("events", p.false_alarms.events).field("hours", p.false_alarms.hours).field("per_hour", p.false_alarms.per_hour());
  j.field("per_hour_lo", p.false_alarms.lo).field("per_hour_hi", p.false_alarms.hi);
  j.field("drives", p.false_alarms.drives).field("drives_fired", p.false_alarms.drives_fired);
  j.end_object();
  for (const auto& [name, t] : {std::pair{"selection", &p.selection}, std::pair{"test1", &p.test1}}) {
    j.key(name).begin_object();
    j.field("drives", t->drives).field("far", t->far).field("in_time", t->in_time).field("late", t->late).field("never", t->never);
    j.end_object();
  }
  j.end_object();
}

void write_json(const std::string& path, const std::vector<sim::CandidateResult>& results, const sim::StudyDrives& drives,
                int product, double product_rate, const std::optional<PostsCheck>& posts) {
  cli::AtomicOutput out(path);
  {
    cli::JsonWriter j(out);
    j.begin_object();
    j.field("format", "erm-detector-study/1");
    j.key("drives").begin_object();
    for (const auto& [name, set] : {std::pair{"calibration", &drives.calibration}, std::pair{"evaluation", &drives.evaluation},
                                    std::pair{"selection", &drives.selection}, std::pair{"test1", &drives.test1}}) {
      j.key(name).begin_object();
      j.field("drives", static_cast<long>(set->size())).field("hours", hours_of(*set));
      if (!set->empty()) j.field("seed", static_cast<long>(set->front().seed));
      j.end_object();
    }
    j.end_object();
    j.field("product_rate_per_hour", product_rate);
    if (posts) {
      j.key("posts").begin_object();
      j.field("drives", posts->drives).field("with_posts_pct", posts->with_posts_pct);
      j.field("without_posts_same_ule_pct", posts->without_posts_same_ule_pct).field("without_posts_refit_pct", posts->without_posts_refit_pct);
      j.key("refit_ule").begin_object();
      for (const auto& [l, u] : posts->refit_ule) j.field(std::string(1, l), u);
      j.end_object();
      j.end_object();
    }
    j.field("product_default", product >= 0 ? results[static_cast<std::size_t>(product)].candidate.name : std::string());
    j.key("candidates").begin_array();
    for (const auto& r : results) {
      j.begin_object();
      j.field("name", r.candidate.name).field("help", r.candidate.help);
      j.key("roc").begin_array();
      for (const auto& p : r.roc) write_point(j, p);
      j.end_array();
      j.key("paper_points").begin_array();
      for (const auto& p : r.paper_points) write_point(j, p);
      j.end_array();
      j.key("calibration_check").begin_object();
      j.field("events", r.calibration_check.events).field("hours", r.calibration_check.hours);
      j.field("per_hour", r.calibration_check.per_hour());
      j.end_object();
      j.end_object();
    }
    j.end_array();
    j.end_object();
  }  // the writer's newline
  out.commit();
}

// The ROC: false alarms per hour (log10) across, share of selection drives first triggered at
// 4-20 m up; one line per candidate, the paper's ULe as a dashed cross. A point with no false
// alarm stands at its 95 % upper bound (none seen in the evaluation's hours: at most that).
void draw_roc(const std::string& path, const std::vector<sim::CandidateResult>& results) {
  auto x_of = [](const sim::RateEstimate& r) { return std::log10(r.events > 0 ? r.per_hour() : r.hi); };
  cli::RgbImage image(900, 640, {255, 255, 255});
  cli::Chart chart(image, 10, 30, 880, 600, {-1.0, 3.0}, {0.0, 100.0});
  chart.frame("", "FALSE ALARMS PER HOUR, LOG10 (NONE SEEN: AT THE 95 % UPPER BOUND)", "% AT 4-20 M");
  cli::draw_text(image, 20, 10, "DETECTOR ROC: NOMINAL FALSE ALARMS AN HOUR AGAINST OBSTACLES FIRST DETECTED AT 4-20 M", {0, 0, 0});
  static constexpr hal::Rgb kColours[] = {{200, 30, 30}, {30, 90, 200}, {30, 150, 60}, {200, 120, 0}, {120, 40, 160}, {0, 150, 150}, {120, 120, 120}, {200, 60, 150}, {90, 60, 20}, {0, 0, 0}, {160, 160, 0}, {60, 200, 200}};
  int row = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    std::vector<double> xs, ys;
    for (const auto& p : results[i].roc) {
      xs.push_back(x_of(p.false_alarms));
      ys.push_back(p.selection.in_time_pct());
    }
    const hal::Rgb colour = kColours[i % std::size(kColours)];
    chart.line(xs, ys, colour, results[i].candidate.name == sim::product_detector_name() ? 4 : 2);
    chart.legend(row++, results[i].candidate.name, colour);
    for (const auto& p : results[i].paper_points) {
      chart.vertical(x_of(p.false_alarms), colour, true);
      chart.horizontal(p.selection.in_time_pct(), colour, true);
      chart.legend(row++, results[i].candidate.name + " WITH THE FILE ULE (DASHED)", colour);
    }
  }
  chart.vertical(0.0, {0, 0, 0}, true);  // 1 an hour
  chart.horizontal(80.0, {0, 0, 0}, true);
  cli::write_png(path, image);
}

// Sets `key` of an object to `value` (replacing it, or appended).
void set_member(cli::JsonValue::Object& object, const std::string& key, cli::JsonValue value) {
  for (auto& [k, v] : object)
    if (k == key) {
      v = std::move(value);
      return;
    }
  object.emplace_back(key, std::move(value));
}

// The product default's calibrated ULe into a thresholds file: locations.X.ule_product and the
// "product_detector" block that says what it was calibrated for (read_thresholds checks it).
// Everything else in the file stays as it was.
void write_product_thresholds(const std::string& path, const sim::StudyPoint& point, const sim::StudyDrives& drives,
                              double product_rate) {
  using V = cli::JsonValue;
  cli::JsonValue doc = cli::read_json_file(path);
  V::Object root = doc.object();
  V::Object locations;
  for (auto& [k, v] : root)
    if (k == "locations") locations = v.object();
  for (const auto& [letter, ule] : point.ule) {
    const std::string name(1, letter);
    V::Object location;
    for (auto& [k, v] : locations)
      if (k == name) location = v.object();
    set_member(location, sim::kProductUleKey, V::make_number(ule));
    set_member(locations, name, V::make_object(location));
  }
  set_member(root, "locations", V::make_object(locations));
  executive::SupervisorConfig product;
  executive::apply_preset(product, executive::DetectorPreset::product);
  const detection::DetectorConfig& d = product.detector;
  V::Object block{
      {"name", V::make_string(sim::product_detector_name())},
      {"signal", V::make_string("corridor")},
      {"rule", V::make_string(d.rule == detection::DetectionRule::persistence ? "persistence" : "extrapolate")},
      {"window_size", V::make_integer(static_cast<std::int64_t>(d.window_size))},
      {"median_window", V::make_integer(static_cast<std::int64_t>(d.median_window))},
      {"persistence_count", V::make_integer(static_cast<std::int64_t>(d.persistence_count))},
      {"persistence_window", V::make_integer(static_cast<std::int64_t>(d.persistence_window))},
      {"calibrated_per_hour", V::make_number(product_rate)},
      {"calibration", V::make_string("Gumbel fit of the per-drive maxima of the detector's statistic, per location, on " +
                                     std::to_string(drives.calibration.size()) + " nominal drives (" + fixed(hours_of(drives.calibration), 2) +
                                     " h) of seed " + std::to_string(drives.calibration.front().seed) + " (erm-sim detector-study)")},
  };
  set_member(root, "product_detector", V::make_object(block));
  cli::AtomicOutput out(path);
  {
    cli::JsonWriter j(out);
    cli::write_json(j, V::make_object(root));
  }
  out.commit();
}

}  // namespace

int detector_study_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim detector-study",
                 "Calibrates every candidate detector on nominal drives to a false-alarm rate per hour,\n"
                 "sweeps that rate for each candidate's ROC, and measures each point on drives the\n"
                 "calibration never saw: nominal drives of another seed and obstacle drives (issue 28).");
  args.option("out", "DIR", "where the study goes: detector_study.json, detector_study.md, roc.png")
      .option("cache", "DIR", "recorded drives are kept here and re-used (erm-series/1 files)", "build/detector-study")
      .option("calibration-drives", "N", "nominal drives per scenario for the calibration", "200")
      .option("evaluation-drives", "N", "nominal drives per scenario for the evaluation", "400")
      .option("obstacle-drives", "N", "obstacle drives per scenario for the selection of the default", "20")
      .option("calibration-seed", "S", "the calibration drives' seed", "101")
      .option("evaluation-seed", "S", "the evaluation drives' seed", "102")
      .option("selection-seed", "S", "the selection drives' seed", "103")
      .option("test1-seed", "S", "Test 1's seed (its 20 drives per scenario are reported, never used to choose)", "1")
      .option("rates", "LIST", "the ROC's calibration rates, false alarms per hour", "0.1,0.2,0.5,1,2,5,10,30,100,300,1000")
      .option("product-rate", "R", "the rate the product default is calibrated to (one of --rates)", "0.5")
      .option("model", "MODEL", "the VAE (.ermq or .safetensors)", "runtime/models/vae.ermq")
      .option("thresholds", "FILE", "the paper's ULe per location (key ule)", "runtime/models/vae.thresholds.json")
      .option("jobs", "J", "threads for recording", "2")
      .option("posts-drives", "N", "nominal drives per scenario without the lamp posts, for the posts check (0 = none)", "50")
      .option("write-thresholds", "FILE", "write the product default's calibrated ULe (ule_product) and what it was\n"
                                          "calibrated for (product_detector) into this thresholds file");
  if (!args.parse(argc, argv, 2)) return 0;
  const std::string out_dir = args.get("out");
  cli::prepare_output_directory(out_dir);
  const auto scenarios = sim::load_suite("sim/scenarios");
  const auto jobs = static_cast<unsigned>(args.get_int("jobs", 1, 64));
  auto seed = [&](const char* name) { return static_cast<std::uint64_t>(args.get_int(name, 0, 0x7FFF'FFFF'FFFF'FFFF)); };
  auto count = [&](const char* name) { return static_cast<int>(args.get_int(name, 1, 100'000)); };

  sim::StudyConfig config;
  for (const auto& item : cli::split_list(args.get("rates"))) {
    const auto v = cli::parse_double(item);
    if (!v || !(*v > 0.0)) throw cli::UsageError("--rates: expected positive numbers, got " + cli::quote(item));
    config.rates_per_hour.push_back(*v);
  }
  config.product_rate_per_hour = args.get_double("product-rate");
  if (std::find(config.rates_per_hour.begin(), config.rates_per_hour.end(), config.product_rate_per_hour) == config.rates_per_hour.end())
    throw cli::UsageError("--product-rate: must be one of --rates, got " + args.get("product-rate"));
  config.paper_ule = sim::read_thresholds(args.get("thresholds"), "ule");
  config.loop_length_m = sim::nominal_town().road().length_m();

  const std::string cache = args.get("cache");
  const std::string model = args.get("model");
  sim::StudyDrives drives;
  drives.calibration = drive_set({"calibration", seed("calibration-seed"), count("calibration-drives"), false}, scenarios, cache, model, jobs);
  drives.evaluation = drive_set({"evaluation", seed("evaluation-seed"), count("evaluation-drives"), false}, scenarios, cache, model, jobs);
  drives.selection = drive_set({"selection", seed("selection-seed"), count("obstacle-drives"), true}, scenarios, cache, model, jobs);
  drives.test1 = drive_set({"test1", seed("test1-seed"), 20, true}, scenarios, cache, model, jobs);
  std::cout << "nominal driving: calibration " << fixed(hours_of(drives.calibration), 2) << " h, evaluation "
            << fixed(hours_of(drives.evaluation), 2) << " h\n";

  const auto results = sim::run_study(sim::study_candidates(), drives, config);
  std::optional<PostsCheck> posts;
  if (const int n = static_cast<int>(args.get_int("posts-drives", 0, 100'000)); n > 0) {
    const auto cal_np = drive_set({"calibration_no_posts", seed("calibration-seed"), n, false, false}, scenarios, cache, model, jobs);
    const auto eval_np = drive_set({"evaluation_no_posts", seed("evaluation-seed"), n, false, false}, scenarios, cache, model, jobs);
    posts = posts_check(drives.evaluation, cal_np, eval_np, config.paper_ule);
    std::cout << "lamp posts and the paper's rule (drives that fire): with posts " << fixed(posts->with_posts_pct, 1)
              << " %; without them, the with-post ULe " << fixed(posts->without_posts_same_ule_pct, 1)
              << " %, ULe re-fitted without them " << fixed(posts->without_posts_refit_pct, 1) << " % (" << posts->drives
              << " drives)\n";
  }
  const int product = sim::choose_product_default(results, config.product_rate_per_hour);
  print_table(std::cout, results, config.product_rate_per_hour);
  std::cout << "product default: " << (product >= 0 ? results[static_cast<std::size_t>(product)].candidate.name : "none qualifies") << "\n";
  write_json(out_dir + "/detector_study.json", results, drives, product, config.product_rate_per_hour, posts);
  if (product < 0 || results[static_cast<std::size_t>(product)].candidate.name != sim::product_detector_name())
    std::cout << "note: the rule chose " << (product >= 0 ? results[static_cast<std::size_t>(product)].candidate.name : "none")
              << ", the shipped product default is " << sim::product_detector_name() << "\n";
  if (args.given("write-thresholds")) {
    for (const auto& r : results)
      if (r.candidate.name == sim::product_detector_name())
        for (const auto& p : r.roc)
          if (p.target_per_hour == config.product_rate_per_hour) write_product_thresholds(args.get("write-thresholds"), p, drives, config.product_rate_per_hour);
    std::cout << "product thresholds: " << args.get("write-thresholds") << "\n";
  }
  draw_roc(out_dir + "/roc.png", results);
  return 0;
}

}  // namespace erm::sim_tool
