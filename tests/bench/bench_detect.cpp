// erm-bench detect: one emergency-detector step (window update, quadratic fit, extrapolation)
// at the paper's M = 15, K = 7, q = 3, against a baseline measured in the same run: the same fit
// solved naively each tick by Householder QR on the 15 x 3 Vandermonde matrix (Eigen).

#include <Eigen/QR>
#include <random>

#include "algorithms/detection/emergency_detector.hpp"
#include "runtime/host/cli/args.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/report.hpp"
#include "tests/bench/timing.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::bench {
namespace {

// The naive detector step: refit from scratch with a general least-squares solver.
struct QrBaseline {
  Eigen::Matrix<double, 15, 3> vandermonde;
  Eigen::Matrix<double, 15, 1> window = Eigen::Matrix<double, 15, 1>::Zero();
  QrBaseline() {
    for (int i = 0; i < 15; ++i) vandermonde.row(i) << 1.0, i + 1.0, (i + 1.0) * (i + 1.0);
  }
  bool step(double error) {
    window.head<14>() = window.tail<14>().eval();
    window(14) = error;
    const Eigen::Vector3d b = vandermonde.householderQr().solve(window);
    double lowest = 1e300;
    for (double i = 20; i <= 22; ++i) lowest = std::min(lowest, b(0) + b(1) * i + b(2) * i * i);
    return lowest > 35.0;
  }
};

}  // namespace

int detect_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench detect", "Times one emergency-detector step (M = 15, K = 7, q = 3).");
  args.option("samples", "N", "timed samples", "20000")
      .option("batch", "B", "steps per timed sample", "16")
      .flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  TimingPlan plan;
  plan.samples = static_cast<std::size_t>(args.get_int("samples", 10, 10'000'000));
  plan.batch = static_cast<std::size_t>(args.get_int("batch", 1, 1000));

  // Nominal-looking errors with occasional ramps, cycled so every step sees fresh input.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nominal(30.0, 2.0);
  std::vector<double> errors(4096);
  for (std::size_t i = 0; i < errors.size(); ++i) {
    errors[i] = nominal(rng) + ((i / 64) % 4 == 3 ? 0.05 * static_cast<double>(i % 64) * static_cast<double>(i % 64) : 0.0);
  }
  std::size_t next = 0;
  volatile bool sink = false;

  detection::EmergencyDetector detector;
  const auto step_us = time_us([&] { sink = detector.step(errors[next++ & 4095]).value().fired; }, plan);
  double allocs_per_step = 0.0;
  {
    constexpr int kCountedSteps = 10000;
    test::AllocationScope scope;
    for (int i = 0; i < kCountedSteps; ++i) sink = detector.step(errors[next++ & 4095]).value().fired;
    allocs_per_step = static_cast<double>(scope.allocations()) / kCountedSteps;
  }

  QrBaseline baseline;
  const auto baseline_us = time_us([&] { sink = baseline.step(errors[next++ & 4095]); }, plan);

  const auto step = cli::summarize(step_us);
  const auto base = cli::summarize(baseline_us);
  Report report("detect");
  report.add_timing("step_us", step, "detector step, us");
  report.add_timing("baseline_qr_us", base, "naive QR refit per step, us");
  report.add("speedup_vs_qr_p50", base.median / step.median, "baseline median / step median");
  report.add("allocs_per_step", allocs_per_step, "heap allocations per detector step");
  report.add("target_step_us_p50", 1.0, "issue target: median <= 1 us");
  report.add("samples", static_cast<double>(plan.samples));
  report.add("batch", static_cast<double>(plan.batch));
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
