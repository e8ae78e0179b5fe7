// erm-bench bo: one GP-UCB responder step (record the new rate as a GP point, re-target every
// point for its new age, maximise the acquisition) at every n = 0..29 GP points, over many
// synthetic 30-step responses; single thread, after warm-up. Each step is timed alone.
// Also: heap allocations per step, and for the first responses every step's acquisition
// maximum against the reference (201 x 201 grid + NLopt polish), whose cost per step is the
// baseline measured in the same run.

#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "runtime/cli/args.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/report.hpp"
#include "tests/support/acquisition_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kSteps = bo::kMaxResponseSteps;

// A synthetic response: the error falls only near an optimum that differs per response.
struct SyntheticResponse {
  bo::ActionPoint optimum;
  std::mt19937_64 noise_rng;
  double error = 30.0;

  explicit SyntheticResponse(std::uint64_t seed) : noise_rng(seed) {
    std::uniform_real_distribution<double> u(0.1, 0.9);
    optimum = {u(noise_rng), u(noise_rng)};
  }
  void apply(const hal::Action& a) {
    const double d2 = (a.a1 - optimum[0]) * (a.a1 - optimum[0]) + (a.a2 - optimum[1]) * (a.a2 - optimum[1]);
    error += d2 / 0.09 - 1.0 + 0.05 * std::normal_distribution<double>(0.0, 1.0)(noise_rng);
  }
};

}  // namespace

int bo_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench bo", "Times one GP-UCB responder step at every n = 0..29 GP points.");
  args.option("responses", "R", "timed 30-step responses", "300")
      .option("warmup", "W", "untimed responses first", "20")
      .option("check", "C", "responses whose every step is checked against the reference", "20")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto responses = static_cast<std::size_t>(args.get_int("responses", 1, 1'000'000));
  const auto warmup = static_cast<std::size_t>(args.get_int("warmup", 0, 1'000'000));
  const auto check = static_cast<std::size_t>(args.get_int("check", 0, 1'000'000));

  bo::GpUcbResponder responder;
  const std::vector<double> before(14, 30.0);
  std::vector<std::vector<double>> step_us(kSteps);  // by n, the GP points the step maximised over
  for (auto& v : step_us) v.reserve(responses);
  std::vector<double> reference_us;
  std::vector<double> evaluations_at_29;
  std::size_t misses = 0, checked = 0;
  std::uint64_t allocations = 0, steps = 0;

  for (std::size_t r = 0; r < warmup + responses; ++r) {
    const bool timed = r >= warmup;
    SyntheticResponse world(r + 1);
    responder.begin(before);
    for (std::size_t i = 0; i < kSteps; ++i) {
      test::AllocationScope scope;
      const auto start = Clock::now();
      const bo::ResponseStep s = responder.step(world.error, {0.9, 0.5});
      const auto elapsed = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
      if (timed) {
        allocations += scope.allocations();
        ++steps;
        step_us[responder.trace().points].push_back(elapsed);
        if (responder.trace().points == kSteps - 1) evaluations_at_29.push_back(static_cast<double>(responder.trace().evaluations));
      }
      if (timed && r - warmup < check && responder.trace().points > 0) {
        bo::ResponseGp gp = responder.gp();  // the reference needs the batch scratch: a copy
        const auto ref_start = Clock::now();
        const auto ref = test::reference_maximum(gp, responder.trace().beta);
        reference_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - ref_start).count());
        ++checked;
        if (ref.value - responder.trace().acquisition > 1e-6 * std::max(ref.range, 1e-300)) ++misses;
      }
      world.apply(s.action);
    }
  }

  Report report("bo");
  std::vector<std::vector<double>> by_n;
  std::vector<double> all;
  for (std::size_t n = 0; n < kSteps; ++n) {
    if (step_us[n].empty()) continue;
    const auto s = cli::summarize(step_us[n]);
    by_n.push_back({static_cast<double>(n), static_cast<double>(s.n), s.median, s.p99, s.max});
    all.insert(all.end(), step_us[n].begin(), step_us[n].end());
  }
  report.add_table("by_n", {"n", "steps", "us_p50", "us_p99", "us_max"}, by_n);
  const auto at29 = cli::summarize(step_us[kSteps - 1]);
  report.add_timing("step_us", at29, "step at n = 29, us");
  report.add_timing("overall_step_us", cli::summarize(all), "step over all n, us");
  report.add("refine_evaluations_p50", cli::summarize(evaluations_at_29).median,
             "posterior-with-gradient evaluations per step at n = 29 (median)");
  const auto reference = cli::summarize(reference_us);
  report.add("reference_us_p50", reference.median, "reference maximiser (grid + NLopt) per step, us (median)");
  report.add("speedup_vs_reference_p50", reference.median / cli::summarize(all).median,
             "reference median / step median (all n)");
  report.add("allocs_per_step", static_cast<double>(allocations) / static_cast<double>(steps),
             "heap allocations per step (counted around each timed step)");
  report.add("misses", static_cast<double>(misses), "steps whose maximum fell short of the reference by > 1e-6 of the range");
  report.add("checked", static_cast<double>(checked), "steps checked against the reference");
  report.add("responses", static_cast<double>(responses));
  report.add("target_step_us_p50", 20.0, "issue target at n = 29: median <= 20 us");
  report.add("target_step_us_p99", 60.0, "issue target at n = 29: p99 <= 60 us");
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
