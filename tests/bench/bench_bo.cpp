// erm-bench bo: one GP-UCB responder step (record the new rate as a GP point, re-target every
// point for its new age, maximise the acquisition) at every n = 0..29 GP points, over many
// synthetic 30-step responses; single thread, after warm-up. Each step is timed alone.
// Also: heap allocations per step, and for the first responses every step's acquisition
// maximum against the reference (201 x 201 grid + NLopt polish), whose cost per step is the
// baseline measured in the same run. Then the same responses again with the tick-path MAP fit
// of the kernel hyperparameters on (ResponderConfig::fit_hyperparameters, METHOD.md section 8,
// D2's option): its step cost beside the fixed hyperparameters'. No target for it: measured.

#include <chrono>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "algorithms/bo/gp_ucb_responder.hpp"
#include "runtime/host/cli/args.hpp"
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

// Step times by n (the GP points the step maximised over), over the timed responses.
struct StepTimes {
  std::vector<std::vector<double>> by_n = std::vector<std::vector<double>>(kSteps);
  std::vector<double> all;
  std::vector<double> evaluations_at_29;  // the maximiser's
  std::vector<double> fit_evaluations;    // the hyperparameter fit's, steps with a fit
  std::uint64_t allocations = 0, steps = 0;
};

// Runs warmup + responses synthetic responses (response r seeded r + 1); `after_step` sees
// each timed step after its timing (the reference check of the first pass).
StepTimes time_responses(bo::GpUcbResponder& responder, std::size_t warmup, std::size_t responses,
                         const std::function<void(std::size_t timed_response)>& after_step) {
  const std::vector<double> before(14, 30.0);
  StepTimes t;
  for (auto& v : t.by_n) v.reserve(responses);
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
        const bo::ResponderTrace& trace = responder.trace();
        t.allocations += scope.allocations();
        ++t.steps;
        t.by_n[trace.points].push_back(elapsed);
        t.all.push_back(elapsed);
        if (trace.points == kSteps - 1) t.evaluations_at_29.push_back(static_cast<double>(trace.evaluations));
        if (trace.points >= 2 && responder.config().fit_hyperparameters) {
          t.fit_evaluations.push_back(static_cast<double>(trace.fit_evaluations));
        }
        after_step(r - warmup);
      }
      world.apply(s.action);
    }
  }
  return t;
}

}  // namespace

int bo_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench bo", "Times one GP-UCB responder step at every n = 0..29 GP points.");
  args.option("responses", "R", "timed 30-step responses", "300")
      .option("warmup", "W", "untimed responses first", "20")
      .option("check", "C", "responses whose every step is checked against the reference", "20")
      .option("fit-iterations", "I", "iterations of the hyperparameter fit in the fit-on pass (0: no such pass)", "8")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto responses = static_cast<std::size_t>(args.get_int("responses", 1, 1'000'000));
  const auto warmup = static_cast<std::size_t>(args.get_int("warmup", 0, 1'000'000));
  const auto check = static_cast<std::size_t>(args.get_int("check", 0, 1'000'000));
  const auto fit_iterations = static_cast<std::size_t>(args.get_int("fit-iterations", 0, 50));

  bo::GpUcbResponder responder;
  std::vector<double> reference_us;
  std::size_t misses = 0, checked = 0;
  const StepTimes fixed = time_responses(responder, warmup, responses, [&](std::size_t timed_response) {
    if (timed_response >= check || responder.trace().points == 0) return;
    bo::ResponseGp gp = responder.gp();  // the reference needs the batch scratch: a copy
    const auto ref_start = Clock::now();
    const auto ref = test::reference_maximum(gp, responder.trace().beta);
    reference_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - ref_start).count());
    ++checked;
    if (ref.value - responder.trace().acquisition > 1e-6 * std::max(ref.range, 1e-300)) ++misses;
  });

  Report report("bo");
  std::vector<std::vector<double>> by_n;
  for (std::size_t n = 0; n < kSteps; ++n) {
    if (fixed.by_n[n].empty()) continue;
    const auto s = cli::summarize(fixed.by_n[n]);
    by_n.push_back({static_cast<double>(n), static_cast<double>(s.n), s.median, s.p99, s.max});
  }
  report.add_table("by_n", {"n", "steps", "us_p50", "us_p99", "us_max"}, by_n);
  const auto at29 = cli::summarize(fixed.by_n[kSteps - 1]);
  const auto overall = cli::summarize(fixed.all);
  report.add_timing("step_us", at29, "step at n = 29, us");
  report.add_timing("overall_step_us", overall, "step over all n, us");
  report.add("refine_evaluations_p50", cli::summarize(fixed.evaluations_at_29).median,
             "posterior-with-gradient evaluations per step at n = 29 (median)");
  const auto reference = cli::summarize(reference_us);
  report.add("reference_us_p50", reference.median, "reference maximiser (grid + NLopt) per step, us (median)");
  report.add("speedup_vs_reference_p50", reference.median / overall.median,
             "reference median / step median (all n)");
  report.add("allocs_per_step", static_cast<double>(fixed.allocations) / static_cast<double>(fixed.steps),
             "heap allocations per step (counted around each timed step)");
  report.add("misses", static_cast<double>(misses), "steps whose maximum fell short of the reference by > 1e-6 of the range");
  report.add("checked", static_cast<double>(checked), "steps checked against the reference");
  report.add("responses", static_cast<double>(responses));
  report.add("target_step_us_p50", 20.0, "issue target at n = 29: median <= 20 us");
  report.add("target_step_us_p99", 60.0, "issue target at n = 29: p99 <= 60 us");

  if (fit_iterations > 0) {
    bo::ResponderConfig config;
    config.fit_hyperparameters = true;
    config.fit_iterations = fit_iterations;
    bo::GpUcbResponder fitting;
    (void)fitting.configure(config);
    const StepTimes fit = time_responses(fitting, warmup, responses, [](std::size_t) {});
    const auto fit_at29 = cli::summarize(fit.by_n[kSteps - 1]);
    const auto fit_overall = cli::summarize(fit.all);
    report.add_timing("fit_step_us", fit_at29, "step with the hyperparameter fit at n = 29, us");
    report.add_timing("fit_overall_step_us", fit_overall, "step with the fit over all n, us");
    report.add("fit_ratio_p50", fit_at29.median / at29.median, "fit on / fit off, median step at n = 29");
    report.add("fit_ratio_p99", fit_at29.p99 / at29.p99, "fit on / fit off, p99 step at n = 29");
    report.add("fit_overall_ratio_p50", fit_overall.median / overall.median, "fit on / fit off, median step over all n");
    const auto evaluations = cli::summarize(fit.fit_evaluations);
    report.add("fit_evaluations_p50", evaluations.median, "GP refactors per fit (median over steps with >= 2 points)");
    report.add("fit_evaluations_max", evaluations.max, "GP refactors per fit (max)");
    report.add("fit_iterations", static_cast<double>(fit_iterations), "the fit's iteration bound");
    report.add("fit_allocs_per_step", static_cast<double>(fit.allocations) / static_cast<double>(fit.steps),
               "heap allocations per step with the fit (counted around each timed step)");
  }
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
