// erm-sim dataset: nominal, obstacle-free driving for VAE training. The autopilot drives
// segments of a fixed length, each from a random point of the loop, in a random direction, at
// 20 or 30 km/h, under random lighting (the robustness suite's ranges) or the paper suite's one
// fixed light (--lighting fixed, METHOD.md D3), with camera noise;
// every tick's frame is written to a dataset file (sim/dataset/dataset_file.hpp).
//
// With --heading-offset-deg or --lateral-offset-m, a share of the drives starts turned from the
// lane's heading and displaced from its centre, as after a disturbance, and the autopilot brings
// the car back: the data then also holds views at an angle to the lane, which lane-following on
// a loop without junctions never shows (CARLA's junctions gave the paper's VAE such views).
// Without them, the random draws and so the files are the same as before these options existed.
//
// With --approach-share, that share of the drives starts in the forward lane 10-90 m before one
// of the five locations A-E (drawn uniformly): more coverage of the roads the scenarios approach
// on (issue 17), still without any obstacle. The draws of the other drives are unchanged.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

#include "hal/base/split_mix.hpp"
#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/message_text.hpp"
#include "runtime/host/cli/progress_bar.hpp"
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
      .option("drive-s", "T", "length of each drive segment, s", "30")
      .option("heading-offset-deg", "H", "perturbed drives start turned by up to H degrees from the lane", "0")
      .option("lateral-offset-m", "M", "perturbed drives start displaced by up to M m from the lane centre", "0")
      .option("perturbed-share", "P", "share of the drives that start perturbed (with H or M > 0)", "0.5")
      .option("approach-share", "P", "share of the drives that start on a scenario's approach: the forward\n"
                                     "lane, 10-90 m before location A-E",
              "0")
      .option("lighting", "KIND", "drawn (per drive, the robustness suite's ranges) or fixed (the paper\n"
                                  "suite's one light, METHOD.md D3)",
              "drawn");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto frames = static_cast<std::uint64_t>(args.get_int("frames", 1, 100'000'000));
  const auto seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 0x7FFF'FFFF'FFFF'FFFF));
  const double drive_s = args.get_double("drive-s");
  if (!(drive_s >= 1.0 && drive_s <= 3600.0)) throw cli::UsageError("--drive-s: must be in [1, 3600], got " + args.get("drive-s"));

  const double heading_offset_deg = args.get_double("heading-offset-deg");
  if (!(heading_offset_deg >= 0.0 && heading_offset_deg <= 90.0))
    throw cli::UsageError("--heading-offset-deg: must be in [0, 90], got " + args.get("heading-offset-deg"));
  const double lateral_offset_m = args.get_double("lateral-offset-m");
  if (!(lateral_offset_m >= 0.0 && lateral_offset_m <= 3.0))
    throw cli::UsageError("--lateral-offset-m: must be in [0, 3], got " + args.get("lateral-offset-m"));
  const double perturbed_share = args.get_double("perturbed-share");
  if (!(perturbed_share >= 0.0 && perturbed_share <= 1.0))
    throw cli::UsageError("--perturbed-share: must be in [0, 1], got " + args.get("perturbed-share"));
  const bool perturb = heading_offset_deg > 0.0 || lateral_offset_m > 0.0;
  const double approach_share = args.get_double("approach-share");
  if (!(approach_share >= 0.0 && approach_share <= 1.0))
    throw cli::UsageError("--approach-share: must be in [0, 1], got " + args.get("approach-share"));
  const std::string lighting_kind = args.get("lighting");
  if (lighting_kind != "drawn" && lighting_kind != "fixed")
    throw cli::UsageError("--lighting: expected drawn or fixed, got " + cli::quote(lighting_kind));
  using Fixed = sim::FixedLight;
  const sim::Lighting fixed_light =
      sim::make_lighting(Fixed::sun_elevation_deg, Fixed::sun_azimuth_deg, Fixed::brightness, Fixed::haze);

  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  sim::Renderer renderer{sim::CameraConfig{}};
  base::SplitMix64 rng(seed);
  sim::DatasetWriter writer(args.get("out"), seed);
  hal::Image frame;
  cli::ProgressBar bar("dataset", frames);
  while (writer.frames() < frames) {
    sim::Lane lane = rng.uniform() < 0.5 ? sim::Lane::forward : sim::Lane::backward;
    const double speed_mps = (rng.uniform() < 0.5 ? 20.0 : 30.0) / 3.6;
    sim::NominalStart start{.loop_fraction = rng.uniform(), .lane = lane, .speed_mps = speed_mps, .duration_s = drive_s};
    if (approach_share > 0.0 && rng.uniform() < approach_share) {
      const char id = static_cast<char>('A' + std::min(4, static_cast<int>(5.0 * rng.uniform())));
      const double before_m = uniform_in(rng, 10.0, 90.0);
      const double length_m = map.road().length_m();
      const double s_m = std::fmod(map.location(id)->s_m - before_m + length_m, length_m);
      lane = sim::Lane::forward;
      start.lane = lane;
      start.loop_fraction = s_m / length_m;
    }
    if (perturb && rng.uniform() < perturbed_share) {
      start.heading_offset_rad = uniform_in(rng, -heading_offset_deg, heading_offset_deg) * std::numbers::pi / 180.0;
      start.lateral_offset_m = uniform_in(rng, -lateral_offset_m, lateral_offset_m);
    }
    sim::Episode episode(map, start, vehicle);
    sim::Autopilot autopilot(map.road(), vehicle, lane, speed_mps);
    const double elevation = uniform_in(rng, 15.0, 75.0), azimuth = uniform_in(rng, 0.0, 360.0);
    const double brightness = uniform_in(rng, 0.8, 1.2), haze = uniform_in(rng, 0.0, 0.2);
    // Drawn either way, so that the routes and the noise are the same for both kinds.
    const sim::Lighting lighting =
        lighting_kind == "fixed" ? fixed_light : sim::make_lighting(elevation, azimuth, brightness, haze);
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
