// erm-bench tick: the firmware's whole tick (executive::Supervisor::tick: int8 VAE, detector,
// GP-UCB responder step, state machine) at the heaviest point of a response, step 30, when the
// GP holds n = 29 points. Baseline in the same run: a monitoring tick (VAE + detector only), so
// the responder's share is the difference. Target (issue 7): p99 <= 1 ms.

#include <chrono>
#include <memory>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/parameters.hpp"
#include "hal/base/split_mix.hpp"
#include "runtime/executive/supervisor.hpp"
#include "runtime/host/cli/args.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/report.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::bench {

int tick_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench tick",
                 "Times the supervisor's whole tick with the int8 VAE and the GP-UCB responder: at\n"
                 "response step 30 (n = 29 GP points), and while monitoring (the baseline).");
  args.option("responses", "N", "responses timed (one n = 29 sample each)", "200").flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto responses = static_cast<std::size_t>(args.get_int("responses", 2, 1'000'000));

  // A model with PyTorch's initial weights, quantised on a few structured frames: the
  // arithmetic (and so the time) does not depend on what the weights learned.
  std::vector<float> params(vae::kParameterCount);
  vae::initialise_parameters(params, 1);
  std::vector<hal::Image> frames(8);
  base::SplitMix64 rng(3);
  for (auto& f : frames)
    for (std::size_t k = 0; k < hal::kImageValues; ++k) f.pixels[k] = static_cast<std::uint8_t>(96 + (k / 192) % 64 + rng.next() % 32);
  std::vector<const unsigned char*> calibration;
  for (const auto& f : frames) calibration.push_back(f.pixels.data());
  auto model = std::make_unique<int8::Int8Vae>(int8::quantize(params, calibration).model);
  executive::Int8VaeObservation observation(*model);
  auto responder = std::make_unique<bo::GpUcbResponder>();
  auto supervisor = std::make_unique<executive::Supervisor>(observation, *responder);
  executive::SupervisorConfig config;
  config.detector.ule = detection::kUleNeverFires;  // responses by the manual trigger only
  config.recovery_ticks = 1;
  (void)supervisor->configure(config);

  using Clock = std::chrono::steady_clock;
  std::vector<double> step30_ms, monitor_ms, all_response_ms;
  step30_ms.reserve(responses);  // reserved: the allocation count below is the tick's alone
  monitor_ms.reserve(responses);
  all_response_ms.reserve(30 * responses);
  std::uint64_t tick = 0;
  double allocations = 0.0;
  auto run_tick = [&](bool trigger) {
    hal::Image& frame = frames[tick % frames.size()];
    const hal::TimePoint now{std::chrono::duration_cast<hal::Duration>(std::chrono::milliseconds(50) * tick)};
    frame.timestamp = now;
    frame.sequence = static_cast<std::uint32_t>(tick);
    executive::TickInputs in;
    in.now = now;
    in.frame = &frame;
    in.policy_action = {0.5 + 0.1 * rng.uniform(), 0.5};
    in.policy_timestamp = now;
    in.manual_trigger = trigger;
    in.vehicle.speed_mps = 5.56;  // cruising at 20 km/h: the detector stays armed
    in.vehicle_timestamp = now;
    const auto start = Clock::now();
    const executive::TickOutput out = supervisor->tick(in);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    ++tick;
    return std::pair{out, ms};
  };
  for (int k = 0; k < 20; ++k) (void)run_tick(false);  // warm-up
  for (std::size_t r = 0; r < responses; ++r) {
    test::AllocationScope scope;
    (void)run_tick(false);  // the trigger must rise: one tick with it low
    for (std::uint16_t step = 1; step <= 30; ++step) {
      const auto [out, ms] = run_tick(true);
      if (out.response_step == 0) break;
      all_response_ms.push_back(ms);
      if (out.response_step == 30) step30_ms.push_back(ms);
    }
    const auto [out, ms] = run_tick(false);
    if (out.response_step == 0) monitor_ms.push_back(ms);
    allocations += static_cast<double>(scope.allocations());
  }

  const auto s30 = cli::summarize(step30_ms);
  const auto mon = cli::summarize(monitor_ms);
  Report report("tick");
  report.add_timing("tick_ms", s30, "whole tick at response step 30 (n = 29), ms");
  report.add_timing("monitor_tick_ms", mon, "monitoring tick (VAE + detector), ms");
  report.add_timing("response_tick_ms", cli::summarize(all_response_ms), "every response tick, steps 1..30, ms");
  report.add("responder_share_ms_p50", s30.median - mon.median, "tick_ms_p50 - monitor_tick_ms_p50");
  report.add("allocs_per_tick", allocations / static_cast<double>(tick), "heap allocations per tick");
  report.add("kernel_int8", static_cast<double>(static_cast<int>(model->isa())), std::string(int8::to_string(model->isa())));
  report.add("target_tick_ms_p99", 1.0, "issue target: p99 <= 1 ms");
  report.add("responses", static_cast<double>(responses));
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
