// erm-sim contact-sheet: every scenario of a directory at its manual trigger distance, in a
// labelled grid, so a person can check at a glance what the camera sees.

#include <cmath>
#include <iostream>
#include <string>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/png_io.hpp"
#include "runtime/host/cli/progress_bar.hpp"
#include "sim/render/frame_png.hpp"
#include "sim/tools/erm_sim/approach.hpp"
#include "sim/tools/erm_sim/commands.hpp"

namespace erm::sim_tool {

int contact_sheet_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim contact-sheet",
                 "Renders every scenario_*.json of a directory at its manual trigger distance and\n"
                 "tiles the frames, labelled with id, obstacle and location, into one PNG.");
  args.option("scenarios", "DIR", "directory of scenario files", "sim/scenarios")
      .option("seed", "S", "seed of the scenario draws", "1")
      .option("scale", "K", "pixels per camera pixel", "4")
      .required("out", "PNG", "output file");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto suite = sim::load_suite(args.get("scenarios"));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const int scale = static_cast<int>(args.get_int("scale", 1, 16));

  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(suite.size()))));
  const int rows = (static_cast<int>(suite.size()) + columns - 1) / columns;
  const int tile = 64 * scale, label = 12 * 2, margin = 8;
  cli::RgbImage sheet(columns * (tile + margin) + margin, rows * (tile + label + margin) + margin, {32, 32, 32});
  cli::ProgressBar bar("contact-sheet", suite.size());
  for (std::size_t k = 0; k < suite.size(); ++k) {
    const auto& s = suite[k];
    const cli::RgbImage frame = cli::scale_nearest(sim::to_rgb_image(frame_at_distance(s, seed, s.manual_trigger_distance_m)), scale);
    const int x0 = margin + static_cast<int>(k) % columns * (tile + margin);
    const int y0 = margin + static_cast<int>(k) / columns * (tile + label + margin);
    for (int y = 0; y < frame.height; ++y) {
      for (int x = 0; x < frame.width; ++x) sheet.set(x0 + x, y0 + label + y, frame.at(x, y));
    }
    // "1 car A" within the tile, never into the next one: the large font if the label fits, else
    // the small one, the obstacle's type cut with ".." if even that is too wide (id and location stay).
    const std::string head = std::to_string(s.id) + " ", tail = std::string(" ") + s.location;
    std::string type = s.obstacle.type;
    for (char& c : type) c = c == '_' ? ' ' : c;  // the bitmap font has no underscore
    const int text_scale = cli::text_width(head + type + tail, 2) <= tile ? 2 : 1;
    const int room = tile - cli::text_width(head + tail, text_scale) - text_scale;
    const std::string text = cli::fit_text(head + cli::fit_text(type, room, text_scale) + tail, tile, text_scale);
    cli::draw_text(sheet, x0, y0 + 4, text, {230, 230, 230}, text_scale);
    bar.update(k + 1);
  }
  bar.finish();
  cli::write_png(args.get("out"), sheet);
  std::cout << args.get("out") << ": " << suite.size() << " scenarios at their trigger distance\n";
  return 0;
}

}  // namespace erm::sim_tool
