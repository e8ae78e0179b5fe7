// erm-bench sim: the simulator's two costs on one core — rendering one 64x64 camera frame
// (default camera: adaptive 3x3 supersampling) and one 20 Hz simulation step of a nominal
// drive (autopilot + vehicle physics + collision and kerb checks) — and their sum, the full
// step an experiment pays per tick (what sim::Simulator::step does: the episode's step, then
// the frame). Targets (issue 4): render <= 0.5 ms, full step <= 1 ms, so that one simulated hour
// (72,000 ticks) takes <= 2 min. By default a short drive and the hour estimated from its mean;
// with --hour the whole hour is driven, rendered and timed.

#include <chrono>
#include <vector>

#include "hal/types/image.hpp"
#include "runtime/host/cli/args.hpp"
#include "sim/autopilot/autopilot.hpp"
#include "sim/episode/episode.hpp"
#include "sim/render/camera.hpp"
#include "sim/render/lighting.hpp"
#include "sim/render/renderer.hpp"
#include "sim/world/town_map.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/report.hpp"

namespace erm::bench {

int sim_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench sim", "Times camera rendering and the simulation step of a nominal drive.");
  args.option("ticks", "N", "timed ticks of a nominal drive (each is one step and one frame)", "2000")
      .flag("hour", "drive one simulated hour (72,000 timed ticks, 40-60 s here) and report its wall time")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  constexpr std::size_t kHourTicks = 72'000;
  constexpr std::size_t kWarmupTicks = 50;
  const bool hour = args.given("hour");
  const auto ticks = hour ? kHourTicks : static_cast<std::size_t>(args.get_int("ticks", 10, 1'000'000));
  using Clock = std::chrono::steady_clock;

  const sim::TownMap& map = sim::nominal_town();
  const sim::VehicleParams vehicle;
  const double speed_mps = 20.0 / 3.6;
  // Long enough for the warm-up, the timed ticks and a margin: the episode must not end early.
  const double duration_s = static_cast<double>(ticks + kWarmupTicks + 100) * sim::kControlPeriod_s;
  const sim::NominalStart start{.loop_fraction = 0.1, .lane = sim::Lane::forward, .speed_mps = speed_mps, .duration_s = duration_s};
  sim::Episode episode(map, start, vehicle);
  sim::Autopilot autopilot(map.road(), vehicle, sim::Lane::forward, speed_mps);
  sim::Renderer renderer{sim::CameraConfig{}};
  const sim::Lighting lighting = sim::make_lighting(45.0, 120.0, 1.0, 0.1);
  hal::Image frame;

  std::vector<double> step_ms, render_ms;
  step_ms.reserve(ticks);
  render_ms.reserve(ticks);
  Clock::time_point timed_start;
  for (std::size_t t = 0; t < ticks + kWarmupTicks && !episode.done(); ++t) {
    if (t == kWarmupTicks) timed_start = Clock::now();
    const auto t0 = Clock::now();
    (void)episode.step(autopilot.act(episode.vehicle()));
    const auto t1 = Clock::now();
    renderer.render(map, {}, episode.vehicle().pose, lighting, 1, episode.tick(), frame);
    const auto t2 = Clock::now();
    if (t < kWarmupTicks) continue;
    step_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    render_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  const double timed_s = std::chrono::duration<double>(Clock::now() - timed_start).count();
  std::vector<double> full_ms(step_ms.size());
  for (std::size_t i = 0; i < full_ms.size(); ++i) full_ms[i] = step_ms[i] + render_ms[i];

  Report report("sim");
  report.add_timing("render_ms", cli::summarize(render_ms), "one 64x64 frame, ms");
  report.add_timing("step_ms", cli::summarize(step_ms), "one 20 Hz step without rendering, ms");
  const auto full = cli::summarize(full_ms);
  report.add_timing("full_step_ms", full, "step + frame, ms");
  if (hour) {
    report.add("hour_s", timed_s, "72,000 full steps driven and rendered, wall time, s");
    report.add("hour_collisions", episode.outcome().collision ? 1.0 : 0.0, "the drive itself: should be 0");
    report.add("hour_kerb_strike_ticks", static_cast<double>(episode.outcome().kerb_strike_ticks),
               "the drive itself: should be 0");
  } else {
    report.add("hour_s_estimate", full.mean * 72000.0 / 1000.0, "72,000 full steps at the measured mean, s");
  }
  report.add("ticks", static_cast<double>(step_ms.size()));
  report.add("target_render_ms_p50", 0.5, "issue target");
  report.add("target_full_step_ms_p50", 1.0, "issue target");
  report.add("target_hour_s", 120.0, "issue target");
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
