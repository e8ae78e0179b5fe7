// erm-sim dataset: nominal, obstacle-free driving for VAE training. The autopilot drives
// segments of a fixed length, each from a random point of the loop, in a random direction, at
// 20 or 30 km/h, under random lighting (the scenarios' nominal ranges), with camera noise;
// every tick's frame is written to a dataset file (sim/dataset/dataset_file.hpp).

#include <iostream>

#include "hal/base/split_mix.hpp"
#include "runtime/cli/args.hpp"
#include "runtime/cli/progress_bar.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/dataset/dataset_file.hpp"
#include "sim/episode/episode.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/tools/erm_sim/commands.hpp"
#include "sim/world/town_map.hpp"

namespace erm::sim_tool {
namespace {

double uniform_in(base::SplitMix64& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

}  // namespace

int dataset_command(int argc, const char* const* argv) {
  cli::Args args("erm-sim dataset",
                 "Writes N frames of nominal, obstacle-free driving with random routes (start and\n"
                 "direction), speeds and lighting, for VAE training.");
  args.required("frames", "N", "frames to write (72000 = one simulated hour at 20 Hz)")
      .required("out", "FILE", "dataset file (format: sim/dataset/dataset_file.hpp)")
      .option("seed", "S", "seed of routes, lighting and noise", "1")
      .option("drive-s", "T", "length of each drive segment, s", "30");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto frames = static_cast<std::uint64_t>(args.get_int("frames", 1, 100'000'000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const double drive_s = args.get_double("drive-s");
  if (!(drive_s >= 1.0 && drive_s <= 3600.0)) throw cli::UsageError("--drive-s: must be in [1, 3600], got " + args.get("drive-s"));

  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  sim::Renderer renderer{sim::CameraConfig{}};
  base::SplitMix64 rng(seed);
  sim::DatasetWriter writer(args.get("out"), seed);
  hal::Image frame;
  cli::ProgressBar bar("dataset", frames);
  while (writer.frames() < frames) {
    const sim::Lane lane = rng.uniform() < 0.5 ? sim::Lane::forward : sim::Lane::backward;
    const double speed_mps = (rng.uniform() < 0.5 ? 20.0 : 30.0) / 3.6;
    sim::Episode episode(map, sim::NominalStart{rng.uniform(), lane, speed_mps, drive_s}, vehicle);
    sim::Autopilot autopilot(map.road(), vehicle, lane, speed_mps);
    const double elevation = uniform_in(rng, 15.0, 75.0), azimuth = uniform_in(rng, 0.0, 360.0);
    const double brightness = uniform_in(rng, 0.8, 1.2), haze = uniform_in(rng, 0.0, 0.2);
    const sim::Lighting lighting = sim::make_lighting(elevation, azimuth, brightness, haze);
    const std::uint64_t noise_seed = rng.next();
    while (!episode.done() && writer.frames() < frames) {
      (void)episode.step(autopilot.act(episode.vehicle()));
      const auto& v = episode.vehicle();
      renderer.render(map, {}, v.pose, lighting, noise_seed, static_cast<std::uint32_t>(writer.frames()), frame);
      writer.add(frame, {static_cast<float>(v.pose.x_m), static_cast<float>(v.pose.y_m),
                         static_cast<float>(v.pose.yaw_rad), static_cast<float>(v.speed_mps)});
      bar.update(writer.frames());
    }
  }
  writer.close();
  bar.finish();
  std::cout << args.get("out") << ": " << writer.frames() << " frames, seed " << seed << "\n";
  return 0;
}

}  // namespace erm::sim_tool
