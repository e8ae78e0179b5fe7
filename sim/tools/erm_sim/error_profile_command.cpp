// erm-sim error-profile: how the VAE sees the nine scenarios. Each run drives a scenario's
// approach with the autopilot (no response) and, every tick, renders the camera frame twice:
// with the obstacle and, from the same pose, lighting and noise, without it. The second gives
// the nominal errors of exactly those places, so the figure can show the obstacle's error
// against the nominal band it must rise out of, and the nominal errors per location are what
// ULe is calibrated from (toolchain/ship-model.sh).
//
// Writes into --out-dir: error_vs_distance.png (one panel per scenario), reconstructions.png
// (frames beside their reconstructions), nominal_errors_<location>.txt,
// detector_statistic_max.txt and profile.json.
//
// The detector's own statistic on the nominal errors is recorded too: min of its last q
// extrapolated values (what must exceed ULe to fire), per location; its maximum over the
// nominal runs is the lowest ULe at which the detector would not have fired on any of them.
//
// Beside each nominal error stands the frame's detail reference (sim/render/frame_detail.hpp:
// the error of its own 3 x 3 box blur), drawn per place and reported per location, so a reader
// sees how much of the nominal e_t is fine detail a blurry reconstruction cannot keep.
//
// With --yaw-offset DEG each nominal frame is also rendered with the car turned DEG degrees
// from its pose (left for positive DEG), as a steering response would show the camera, and
// profile.json reports that error per location beside the nominal one.
//
// With --int8 BLOB the same frames also go through the int8 model, and profile.json reports
// |e_int8 - e_float| / e_float over every frame and, with --thresholds, how often the detector
// (METHOD.md section 4, per-location ULe) decides the same on both error series.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>

#include "algorithms/detection/emergency_detector.hpp"
#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/chart.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "runtime/host/cli/summary_stats.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/model_io/vae_file.hpp"
#include "runtime/model_io/int8_file.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"
#include "sim/experiment/thresholds.hpp"
#include "sim/render/frame_detail.hpp"
#include "sim/render/frame_png.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

constexpr double kBinWidth_m = 1.0;
constexpr double kRiseFactor = 1.2;

struct Tick {
  double distance_m;  // along the lane, centre to centre
  double obstacle_error, nominal_error;
  double nominal_blur_error;                                   // the nominal frame's 3 x 3 box-blur error (its detail reference)
  double nominal_yawed_error = 0.0;                            // with --yaw-offset: the nominal view, the car turned
  double obstacle_error_int8 = 0.0, nominal_error_int8 = 0.0;  // with --int8
};

struct Models {
  vae::FloatVae* float_model;
  int8::Int8Vae* int8_model;    // may be null
  double yaw_offset_rad = 0.0;  // 0: no turned view
};

struct Snapshot {  // the frames at the manual trigger distance, for the reconstructions picture
  hal::Image nominal, obstacle;
  std::vector<float> nominal_recon, obstacle_recon;
  double nominal_error = 0.0, obstacle_error = 0.0;
};

double error_of(vae::FloatVae& model, const hal::Image& frame) {
  const auto e = model.reconstruction_error(frame);
  if (!e.ok()) throw cli::InputError("the model's reconstruction is not finite");
  return e.value();
}

std::vector<Tick> profile_run(const sim::Scenario& scenario, std::uint64_t seed, std::uint32_t replication,
                              const Models& models, sim::Renderer& renderer, Snapshot* snapshot) {
  vae::FloatVae& model = *models.float_model;
  const sim::ScenarioDraw d = sim::draw(scenario, seed, replication);
  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  sim::Episode episode(map, sim::make_setup(scenario, d), vehicle);
  sim::Autopilot autopilot(map.road(), vehicle, sim::Lane::forward, episode.target_speed_mps());
  const auto obstacle = sim::render_primitives(episode.obstacle_parts());
  const auto lighting = sim::make_lighting(d.sun_elevation_deg, d.sun_azimuth_deg, d.brightness, d.haze);
  std::vector<Tick> ticks;
  auto frame = std::make_unique<hal::Image>();
  auto empty = std::make_unique<hal::Image>();
  bool snapped = false;
  while (!episode.done()) {
    const double distance = episode.obstacle_distance().along_lane_m;
    if (distance < 0.0) break;
    renderer.render(map, obstacle, episode.vehicle().pose, lighting, d.noise_seed, episode.tick(), *frame);
    renderer.render(map, {}, episode.vehicle().pose, lighting, d.noise_seed, episode.tick(), *empty);
    Tick t{distance, error_of(model, *frame), 0.0, sim::box_blur_3x3_error(*empty)};
    if (snapshot && !snapped && distance <= scenario.manual_trigger_distance_m) {
      snapshot->obstacle = *frame;
      snapshot->obstacle_recon.assign(model.reconstruction().begin(), model.reconstruction().end());
      snapshot->obstacle_error = t.obstacle_error;
    }
    t.nominal_error = error_of(model, *empty);
    if (snapshot && !snapped && distance <= scenario.manual_trigger_distance_m) {
      snapshot->nominal = *empty;
      snapshot->nominal_recon.assign(model.reconstruction().begin(), model.reconstruction().end());
      snapshot->nominal_error = t.nominal_error;
      snapped = true;
    }
    if (models.int8_model != nullptr) {
      t.obstacle_error_int8 = models.int8_model->reconstruction_error(*frame).value();
      t.nominal_error_int8 = models.int8_model->reconstruction_error(*empty).value();
    }
    if (models.yaw_offset_rad != 0.0) {  // last: it re-renders `empty`
      sim::Pose2 turned = episode.vehicle().pose;
      turned.yaw_rad += models.yaw_offset_rad;
      renderer.render(map, {}, turned, lighting, d.noise_seed, episode.tick(), *empty);
      t.nominal_yawed_error = error_of(model, *empty);
    }
    ticks.push_back(t);
    (void)episode.step(autopilot.act(episode.vehicle()));
  }
  return ticks;
}

struct Profile {
  const sim::Scenario* scenario = nullptr;
  std::vector<double> bin_distance, band_lo, band_hi, obstacle_median, blur_median;
  double nominal_p99 = 0.0;  // over every nominal tick of the scenario's runs
  // Farthest distance from which the obstacle's median e_t stays, all the way in, above
  // kRiseFactor x the nominal band's top at the same place: the obstacle's own signal.
  double rise_distance_m = 0.0;
  // The same against the run's nominal p99 (what a single threshold for the place would see).
  double above_p99_distance_m = 0.0;
  double obstacle_peak = 0.0;
};

Profile summarise(const sim::Scenario& s, const std::vector<std::vector<Tick>>& runs) {
  Profile p;
  p.scenario = &s;
  std::map<int, std::vector<double>> nominal_bins, obstacle_bins, blur_bins;
  std::vector<double> all_nominal;
  for (const auto& run : runs)
    for (const auto& t : run) {
      const int bin = static_cast<int>(std::floor(t.distance_m / kBinWidth_m));
      nominal_bins[bin].push_back(t.nominal_error);
      obstacle_bins[bin].push_back(t.obstacle_error);
      blur_bins[bin].push_back(t.nominal_blur_error);
      all_nominal.push_back(t.nominal_error);
      p.obstacle_peak = std::max(p.obstacle_peak, t.obstacle_error);
    }
  std::sort(all_nominal.begin(), all_nominal.end());
  p.nominal_p99 = all_nominal.empty() ? 0.0 : cli::quantile_sorted(all_nominal, 0.99);
  for (auto& [bin, values] : nominal_bins) {
    std::sort(values.begin(), values.end());
    auto& obstacle = obstacle_bins[bin];
    std::sort(obstacle.begin(), obstacle.end());
    auto& blur = blur_bins[bin];
    std::sort(blur.begin(), blur.end());
    p.bin_distance.push_back((bin + 0.5) * kBinWidth_m);
    p.band_lo.push_back(values.front());
    p.band_hi.push_back(values.back());
    p.obstacle_median.push_back(cli::quantile_sorted(obstacle, 0.5));
    p.blur_median.push_back(cli::quantile_sorted(blur, 0.5));
  }
  // Bins ascend in distance: walk outwards from the obstacle while the median stays above.
  for (std::size_t k = 0; k < p.bin_distance.size() && p.obstacle_median[k] > kRiseFactor * p.band_hi[k]; ++k)
    p.rise_distance_m = p.bin_distance[k] + 0.5 * kBinWidth_m;
  for (std::size_t k = 0; k < p.bin_distance.size() && p.obstacle_median[k] > p.nominal_p99; ++k)
    p.above_p99_distance_m = p.bin_distance[k] + 0.5 * kBinWidth_m;
  return p;
}

void draw_profiles(const std::vector<Profile>& profiles, const std::map<char, double>& ule, const std::string& path) {
  constexpr int kPanelW = 420, kPanelH = 260, kColumns = 3;
  const int rows = (static_cast<int>(profiles.size()) + kColumns - 1) / kColumns;
  cli::RgbImage image(kColumns * kPanelW, rows * kPanelH + 24, {245, 245, 245});
  cli::draw_text(image, 8, 8,
                 "Error against distance to the obstacle: median with the obstacle (red), without it at the same places (grey band), "
                 "run p99 (grey dashes), ULe (blue), 3x3 blur of the nominal frame (green)",
                 {30, 30, 30});
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    const Profile& p = profiles[k];
    double y_max = p.obstacle_peak;
    for (double v : p.band_hi) y_max = std::max(y_max, v);
    if (auto it = ule.find(p.scenario->location); it != ule.end()) y_max = std::max(y_max, it->second);
    const double x_max = p.bin_distance.empty() ? 1.0 : p.bin_distance.back() + 1.0;
    cli::Chart chart(image, static_cast<int>(k % kColumns) * kPanelW, 24 + static_cast<int>(k / kColumns) * kPanelH,
                     kPanelW, kPanelH, {0.0, x_max}, {0.0, 1.1 * y_max});
    std::string title = std::to_string(p.scenario->id) + " " + p.scenario->obstacle.type + " at " + p.scenario->location;
    std::replace(title.begin(), title.end(), '_', ' ');
    chart.frame(title, "distance to obstacle, m", "error");
    chart.band(p.bin_distance, p.band_lo, p.band_hi, {200, 200, 200});
    chart.horizontal(p.nominal_p99, {120, 120, 120}, true);
    if (auto it = ule.find(p.scenario->location); it != ule.end()) chart.horizontal(it->second, {40, 80, 220}, true);
    chart.line(p.bin_distance, p.blur_median, {40, 150, 60});
    chart.line(p.bin_distance, p.obstacle_median, {210, 40, 40});
    if (p.rise_distance_m > 0.0) chart.vertical(p.rise_distance_m, {210, 40, 40}, true);
  }
  cli::write_png(path, image);
}

void draw_reconstructions(const std::vector<const sim::Scenario*>& scenarios, const std::vector<Snapshot>& shots,
                          const std::string& path) {
  constexpr int kScale = 3, kTile = 64 * kScale, kGap = 6, kLabel = 34;
  const int columns = static_cast<int>(shots.size());
  cli::RgbImage image(columns * (kTile + kGap) + kGap + 70, 4 * (kTile + kGap) + kLabel + kGap, {40, 40, 40});
  const char* rows[] = {"NOMINAL", "RECON", "OBSTACLE", "RECON"};
  for (int r = 0; r < 4; ++r) cli::draw_text(image, 6, kLabel + r * (kTile + kGap) + kTile / 2, rows[r], {230, 230, 230});
  auto blit = [&](const cli::RgbImage& tile, int x0, int y0) {
    const auto big = cli::scale_nearest(tile, kScale);
    for (int y = 0; y < big.height; ++y)
      for (int x = 0; x < big.width; ++x) image.set(x0 + x, y0 + y, big.at(x, y));
  };
  auto recon_image = [](const std::vector<float>& hwc) {
    cli::RgbImage out(64, 64);
    for (std::size_t k = 0; k < out.pixels.size(); ++k)
      out.pixels[k] = static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(hwc[k], 0.0f, 1.0f)));
    return out;
  };
  for (int c = 0; c < columns; ++c) {
    const Snapshot& s = shots[static_cast<std::size_t>(c)];
    const int x0 = 70 + kGap + c * (kTile + kGap);
    std::string label = std::to_string(scenarios[static_cast<std::size_t>(c)]->id) + " " +
                        scenarios[static_cast<std::size_t>(c)]->obstacle.type;
    std::replace(label.begin(), label.end(), '_', ' ');
    cli::draw_text(image, x0, 6, label, {230, 230, 230});
    char errors[64];
    std::snprintf(errors, sizeof errors, "E %.0f / %.0f", s.nominal_error, s.obstacle_error);
    cli::draw_text(image, x0, 18, errors, {230, 230, 230});
    blit(sim::to_rgb_image(s.nominal), x0, kLabel);
    blit(recon_image(s.nominal_recon), x0, kLabel + (kTile + kGap));
    blit(sim::to_rgb_image(s.obstacle), x0, kLabel + 2 * (kTile + kGap));
    blit(recon_image(s.obstacle_recon), x0, kLabel + 3 * (kTile + kGap));
  }
  cli::write_png(path, image);
}

struct Int8Agreement {
  std::vector<double> relative;  // |e_int8 - e_float| / e_float, every frame
  std::uint64_t decisions = 0, same = 0;
};

// The detector over one run's obstacle errors, float and int8 side by side.
// The detector's statistic (min of the last q extrapolations) along one run's nominal errors.
void detector_statistic(const std::vector<Tick>& run, std::vector<double>& out) {
  detection::DetectorConfig config;
  config.ule = 0.0;  // margin = statistic - ULe
  detection::EmergencyDetector detector;
  (void)detector.configure(config);
  for (const Tick& t : run) {
    const auto d = detector.step(t.nominal_error);
    if (d.ok() && d.value().ready) out.push_back(d.value().margin);
  }
}

void compare_decisions(const std::vector<Tick>& run, double ule, Int8Agreement& out) {
  detection::DetectorConfig config;
  config.ule = ule;
  detection::EmergencyDetector on_float, on_int8;
  (void)on_float.configure(config);
  (void)on_int8.configure(config);
  for (const Tick& t : run) {
    const auto a = on_float.step(t.obstacle_error), b = on_int8.step(t.obstacle_error_int8);
    if (!a.ok() || !b.ok()) continue;
    ++out.decisions;
    if (a.value().fired == b.value().fired) ++out.same;
  }
}

}  // namespace

int error_profile_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim error-profile",
                 "Drives every scenario's approach (autopilot, no response) and records e_t of the\n"
                 "camera frame with the obstacle and of the same view without it. Writes the figures,\n"
                 "the nominal errors per location (for erm-model calibrate) and profile.json.");
  args.required("model", "MODEL", "the VAE, .safetensors")
      .option("scenarios", "DIR", "directory of scenario files", "sim/scenarios")
      .option("runs", "N", "runs per scenario (replications of the seeded draw)", "3")
      .option("seed", "S", "seed of the scenario draws", "1")
      .option("thresholds", "FILE", "ULe per location (JSON, from toolchain/ship-model.sh), drawn if given")
      .option("int8", "BLOB", "also run the int8 model (.ermq) and report its agreement with the float one")
      .option("yaw-offset", "DEG", "also the nominal view with the car turned DEG degrees (left if > 0),\n"
                                   "as a steering response shows it; its error per location in profile.json")
      .required("out-dir", "DIR", "where the figures and files go")
      .flag("json", "print profile.json on stdout too");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto runs = static_cast<std::uint32_t>(args.get_int("runs", 1, 1000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const std::string dir = args.get("out-dir");
  cli::prepare_output_directory(dir);  // before the runs: a bad directory fails now
  const auto ule = args.given("thresholds") ? sim::read_thresholds(args.get("thresholds")) : std::map<char, double>{};

  const auto suite = sim::load_suite(args.get("scenarios"));
  auto model = std::make_unique<vae::FloatVae>(cli::value_or_throw(model_io::read_vae(args.get("model"))).parameters);
  std::unique_ptr<int8::Int8Vae> int8_model;
  if (args.given("int8")) int8_model = std::make_unique<int8::Int8Vae>(cli::value_or_throw(model_io::read_int8_model(args.get("int8"))));
  double yaw_offset_deg = 0.0;
  if (args.given("yaw-offset")) {
    yaw_offset_deg = args.get_double("yaw-offset");
    if (!(std::abs(yaw_offset_deg) > 0.0 && std::abs(yaw_offset_deg) <= 90.0))
      throw cli::UsageError("--yaw-offset: must be in [-90, 0) or (0, 90] degrees, got " + args.get("yaw-offset"));
  }
  const Models models{model.get(), int8_model.get(), yaw_offset_deg * std::numbers::pi / 180.0};
  Int8Agreement agreement;
  sim::Renderer renderer{sim::CameraConfig{}};
  std::vector<Profile> profiles;
  std::vector<Snapshot> shots(suite.size());
  std::vector<const sim::Scenario*> order;
  std::map<char, std::vector<double>> nominal_by_location, blur_by_location, yawed_by_location, statistic_by_location;
  cli::ProgressBar bar("error-profile", suite.size() * runs);
  for (std::size_t s = 0; s < suite.size(); ++s) {
    std::vector<std::vector<Tick>> scenario_runs;
    for (std::uint32_t r = 0; r < runs; ++r) {
      scenario_runs.push_back(profile_run(suite[s], seed, r, models, renderer, r == 0 ? &shots[s] : nullptr));
      detector_statistic(scenario_runs.back(), statistic_by_location[suite[s].location]);
      for (const auto& t : scenario_runs.back()) {
        nominal_by_location[suite[s].location].push_back(t.nominal_error);
        blur_by_location[suite[s].location].push_back(t.nominal_blur_error);
        if (models.yaw_offset_rad != 0.0) yawed_by_location[suite[s].location].push_back(t.nominal_yawed_error);
        if (int8_model) {
          agreement.relative.push_back(std::abs(t.obstacle_error_int8 - t.obstacle_error) / t.obstacle_error);
          agreement.relative.push_back(std::abs(t.nominal_error_int8 - t.nominal_error) / t.nominal_error);
        }
      }
      if (int8_model) {
        if (auto it = ule.find(suite[s].location); it != ule.end()) compare_decisions(scenario_runs.back(), it->second, agreement);
      }
      bar.update(s * runs + r + 1, "scenario " + std::to_string(suite[s].id));
    }
    profiles.push_back(summarise(suite[s], scenario_runs));
    order.push_back(&suite[s]);
  }
  bar.finish();

  draw_profiles(profiles, ule, dir + "/error_vs_distance.png");
  draw_reconstructions(order, shots, dir + "/reconstructions.png");
  {  // "A 406.79": the detector statistic's maximum per location, for toolchain/ship-model.sh
    cli::AtomicOutput out(dir + "/detector_statistic_max.txt");
    out.precision(10);
    for (const auto& [location, values] : statistic_by_location) out << location << ' ' << cli::summarize(values).max << "\n";
    out.commit();
  }
  for (const auto& [location, errors] : nominal_by_location) {
    cli::AtomicOutput out(dir + "/nominal_errors_" + location + ".txt");
    out.precision(10);
    for (double e : errors) out << e << "\n";
    out.commit();
  }
  auto write_profile = [&](std::ostream& os) {
    cli::JsonWriter json(os);
    json.begin_object().field("model", args.get("model")).field("runs_per_scenario", static_cast<std::uint64_t>(runs));
    json.key("scenarios").begin_array();
    for (const auto& p : profiles) {
      // Builder chains are wrapped by hand: with no column limit clang-format would join them.
      // clang-format off
      json.begin_object().field("id", p.scenario->id).field("location", std::string(1, p.scenario->location))
          .field("obstacle", p.scenario->obstacle.type).field("nominal_p99", p.nominal_p99)
          .field("obstacle_peak", p.obstacle_peak).field("rise_distance_m", p.rise_distance_m)
          .field("above_p99_distance_m", p.above_p99_distance_m).end_object();
      // clang-format on
    }
    json.end_array();
    json.key("nominal_by_location").begin_object();
    for (auto [location, errors] : nominal_by_location) {
      const auto summary = cli::summarize(errors);
      const auto statistic = cli::summarize(statistic_by_location[location]);
      // clang-format off
      json.key(std::string(1, location)).begin_object().field("n", static_cast<std::uint64_t>(summary.n))
          .field("median", summary.median).field("p99", summary.p99).field("max", summary.max)
          .field("detector_statistic_max", statistic.max)
          .field("blur_3x3_median", cli::summarize(blur_by_location[location]).median);
      // clang-format on
      if (models.yaw_offset_rad != 0.0)
        json.field("yaw_offset_deg", yaw_offset_deg).field("yawed_median", cli::summarize(yawed_by_location[location]).median);
      json.end_object();
    }
    json.end_object();
    if (int8_model) {
      const auto rel = cli::summarize(agreement.relative);
      // clang-format off
      json.key("int8").begin_object().field("model", args.get("int8"))
          .field("frames", static_cast<std::uint64_t>(rel.n)).field("error_relative_p50", rel.median)
          .field("error_relative_p99", rel.p99).field("error_relative_max", rel.max)
          .field("detector_ticks", agreement.decisions)
          .field("same_decision_fraction", agreement.decisions ? static_cast<double>(agreement.same) / static_cast<double>(agreement.decisions) : 0.0)
          .end_object();
      // clang-format on
    }
    json.end_object();
  };
  {
    cli::AtomicOutput out(dir + "/profile.json");
    write_profile(out);
    out.commit();
  }
  if (args.given("json")) write_profile(std::cout);
  std::cerr << "wrote " << dir << "/error_vs_distance.png, reconstructions.png, profile.json and nominal_errors_*.txt\n";
  return 0;
}

}  // namespace erm::sim_tool
