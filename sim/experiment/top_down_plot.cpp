#include "sim/experiment/top_down_plot.hpp"

#include <algorithm>
#include <cmath>

#include "runtime/host/cli/png_io.hpp"
#include "sim/episode/episode_setup.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim {
namespace {

constexpr double kMarginM = 12.0;

cli::Rgb rgb(const Rgb& c) { return {c.r, c.g, c.b}; }

void draw_ring(cli::RgbImage& image, cli::Point centre, int radius_px) {
  for (int k = 0; k < 64; ++k) {  // 64 short chords
    const double a0 = 2 * M_PI * k / 64, a1 = 2 * M_PI * (k + 1) / 64;
    cli::draw_line(image,
                   {centre.x + static_cast<int>(radius_px * std::cos(a0)), centre.y + static_cast<int>(radius_px * std::sin(a0))},
                   {centre.x + static_cast<int>(radius_px * std::cos(a1)), centre.y + static_cast<int>(radius_px * std::sin(a1))},
                   {255, 0, 255});
  }
}

}  // namespace

std::string draw_top_down(const std::string& png_path, const TopDownRun& run, int px_per_m_int) {
  const TownMap& map = nominal_town();
  const double px_per_m = px_per_m_int;
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  const auto extend = [&](double x, double y) {
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x), y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
  };
  for (const auto& t : run.path) extend(t.pose.x_m, t.pose.y_m);
  if (const auto location = map.location(run.scenario->location)) extend(location->lane_pose.x_m, location->lane_pose.y_m);
  x_lo -= kMarginM, x_hi += kMarginM, y_lo -= kMarginM, y_hi += kMarginM;
  const int width = static_cast<int>((x_hi - x_lo) * px_per_m), height = static_cast<int>((y_hi - y_lo) * px_per_m);
  const auto world = [&](int px, int py) { return Vec2{x_lo + (px + 0.5) / px_per_m, y_hi - (py + 0.5) / px_per_m}; };  // north up
  const auto pixel = [&](double x, double y) {
    return cli::Point{static_cast<int>((x - x_lo) * px_per_m), static_cast<int>((y_hi - y) * px_per_m)};
  };

  // The episode rebuilds the obstacle's world-frame parts; take them from a fresh one.
  const Episode placed(map, make_setup(*run.scenario, run.draw));
  cli::RgbImage image(width, height);
  for (int py = 0; py < height; ++py) {
    for (int px = 0; px < width; ++px) {
      const Vec2 p = world(px, py);
      cli::Rgb c = rgb(map.ground_at(p).colour);
      for (const auto& b : map.buildings())
        if (b.box.footprint.contains(p)) c = rgb(b.colour);
      for (const auto& t : map.trees())
        if (norm(p - t.crown.centre) <= t.crown.radius_m) c = rgb(t.crown_colour);
      for (const auto& part : placed.obstacle_parts()) {
        const bool inside = part.is_cylinder ? norm(p - part.cylinder.centre) <= part.cylinder.radius_m
                                             : part.box.footprint.contains(p);
        if (inside) c = {part.colour_rgb[0], part.colour_rgb[1], part.colour_rgb[2]};
      }
      image.set(px, py, c);
    }
  }
  for (std::size_t i = 1; i < run.path.size(); ++i) {
    const auto& a = run.path[i - 1];
    const auto& b = run.path[i];
    const cli::Rgb colour = b.driver == Driver::responder ? cli::Rgb{255, 140, 0} : cli::Rgb{40, 90, 255};
    cli::draw_line(image, pixel(a.pose.x_m, a.pose.y_m), pixel(b.pose.x_m, b.pose.y_m), colour);
  }
  if (run.collided && !run.path.empty())
    draw_ring(image, pixel(run.path.back().pose.x_m, run.path.back().pose.y_m), static_cast<int>(2.5 * px_per_m));
  cli::draw_text(image, 6, 6, run.title, {0, 0, 0}, 2);
  cli::write_png(png_path, image);
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace erm::sim
