// erm-sim plot: a top-down picture of one run — the road with its markings, buildings, trees,
// the obstacle, and the ego's path coloured by who drove (policy blue, responder orange), with
// a ring around the rear axle where it collided. For people: a run is easier to judge seen
// from above.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "runtime/cli/args.hpp"
#include "runtime/cli/png_io.hpp"
#include "sim/episode/episode.hpp"
#include "sim/episode/run.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/tools/erm_sim/scenario_run.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

constexpr double kMarginM = 12.0;

cli::Rgb rgb(const sim::Rgb& c) { return {c.r, c.g, c.b}; }

}  // namespace

int plot_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim plot", "Runs one scenario and draws it from above as a PNG.");
  declare_run_options(args);
  args.option("px-per-m", "K", "picture scale, pixels per metre", "8").required("out", "PNG", "output file");
  if (!args.parse(argc, argv, 2)) return 0;
  const double px_per_m = static_cast<double>(args.get_int("px-per-m", 1, 50));
  const ScenarioRun scenario_run = run_from_options(args);
  const sim::Scenario& scenario = scenario_run.scenario;
  const sim::RunResult& run = scenario_run.result;
  const sim::ScenarioDraw& d = scenario_run.draw;
  const std::string& responder = scenario_run.responder;
  const std::uint64_t seed = scenario_run.seed;
  const sim::TownMap& map = sim::nominal_town();

  // The window: the path and the obstacle's location, plus a margin.
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  const auto extend = [&](double x, double y) {
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x), y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
  };
  for (const auto& t : run.series) extend(t.pose.x_m, t.pose.y_m);
  const auto location = map.location(scenario.location);
  if (location) extend(location->lane_pose.x_m, location->lane_pose.y_m);
  x_lo -= kMarginM, x_hi += kMarginM, y_lo -= kMarginM, y_hi += kMarginM;
  const int width = static_cast<int>((x_hi - x_lo) * px_per_m), height = static_cast<int>((y_hi - y_lo) * px_per_m);
  const auto world = [&](int px, int py) {
    return sim::Vec2{x_lo + (px + 0.5) / px_per_m, y_hi - (py + 0.5) / px_per_m};  // north up
  };
  const auto pixel = [&](double x, double y) {
    return cli::Point{static_cast<int>((x - x_lo) * px_per_m), static_cast<int>((y_hi - y) * px_per_m)};
  };

  // The episode rebuilds the obstacle's world-frame parts; take them from a fresh one.
  sim::Episode placed(map, sim::make_setup(scenario, d));
  cli::RgbImage image(width, height);
  for (int py = 0; py < height; ++py) {
    for (int px = 0; px < width; ++px) {
      const sim::Vec2 p = world(px, py);
      cli::Rgb c = rgb(map.ground_at(p).colour);
      for (const auto& b : map.buildings()) {
        if (b.box.footprint.contains(p)) c = rgb(b.colour);
      }
      for (const auto& t : map.trees()) {
        if (sim::norm(p - t.crown.centre) <= t.crown.radius_m) c = rgb(t.crown_colour);
      }
      for (const auto& part : placed.obstacle_parts()) {
        const bool inside = part.is_cylinder ? sim::norm(p - part.cylinder.centre) <= part.cylinder.radius_m
                                             : part.box.footprint.contains(p);
        if (inside) c = {part.colour_rgb[0], part.colour_rgb[1], part.colour_rgb[2]};
      }
      image.set(px, py, c);
    }
  }
  for (std::size_t i = 1; i < run.series.size(); ++i) {
    const auto& a = run.series[i - 1];
    const auto& b = run.series[i];
    const cli::Rgb colour = b.driver == sim::Driver::responder ? cli::Rgb{255, 140, 0} : cli::Rgb{40, 90, 255};
    cli::draw_line(image, pixel(a.pose.x_m, a.pose.y_m), pixel(b.pose.x_m, b.pose.y_m), colour);
  }
  if (run.outcome.collision && !run.series.empty()) {
    const auto& last = run.series.back().pose;
    const cli::Point centre = pixel(last.x_m, last.y_m);
    const int r = static_cast<int>(2.5 * px_per_m);
    for (int k = 0; k < 64; ++k) {  // a ring: 64 short chords
      const double a0 = 2 * M_PI * k / 64, a1 = 2 * M_PI * (k + 1) / 64;
      cli::draw_line(image, {centre.x + static_cast<int>(r * std::cos(a0)), centre.y + static_cast<int>(r * std::sin(a0))},
                     {centre.x + static_cast<int>(r * std::cos(a1)), centre.y + static_cast<int>(r * std::sin(a1))},
                     {255, 0, 255});
    }
  }
  const std::string title = "SCENARIO " + std::to_string(scenario.id) + " " + responder + " SEED " + std::to_string(seed) + ": " +
                            (run.outcome.success() ? "SUCCESS" : "COLLISION");
  cli::draw_text(image, 6, 6, title, {0, 0, 0}, 2);
  cli::write_png(args.get("out"), image);
  std::cout << args.get("out") << ": " << width << "x" << height << " px\n";
  return 0;
}

}  // namespace erm::sim_tool
