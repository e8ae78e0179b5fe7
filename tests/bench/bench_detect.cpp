// erm-bench detect: one emergency-detector step (window update, quadratic fit, extrapolation)
// at the paper's M = 15, K = 7, q = 3, against a baseline measured in the same run: the same fit
// solved naively each tick by Householder QR on the 15 x 3 Vandermonde matrix (Eigen). Then the
// detectors beyond the paper (issue 28; each tick's whole detector work, target <= 5 us): the
// running median and the persistence rule, the corridor's e_t (the mask of the path's curvature
// picked, e_t summed over it) and the nominal baseline's residual.

#include <Eigen/QR>
#include <random>

#include "algorithms/detection/corridor.hpp"
#include "algorithms/detection/emergency_detector.hpp"
#include "algorithms/detection/nominal_baseline.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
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

  // The variants, each on the same error stream.
  auto rule = [](std::size_t median, bool persistence) {
    detection::DetectorConfig c;
    c.median_window = median;
    if (persistence) c.rule = detection::DetectionRule::persistence;
    return c;
  };
  struct Variant {
    const char* name;
    detection::DetectorConfig config;
  };
  const Variant variants[] = {{"persist3of3", rule(1, true)}, {"median5", rule(5, false)}, {"median5_persist3of3", rule(5, true)}};
  std::vector<cli::Summary> variant_summaries;
  for (const Variant& v : variants) {
    detection::EmergencyDetector d;
    (void)d.configure(v.config);
    variant_summaries.push_back(cli::summarize(time_us([&] { sink = d.step(errors[next++ & 4095]).value().fired; }, plan)));
  }
  // The corridor: a frame and a reconstruction that differ everywhere; the mask picked by the
  // curvature, e_t summed over it, then the detector's step.
  detection::CorridorMasks masks;
  masks.build({}, {});
  std::vector<std::uint8_t> frame(hal::kImageValues), recon(hal::kImageValues);
  for (std::size_t k = 0; k < frame.size(); ++k) {
    frame[k] = static_cast<std::uint8_t>(k * 7);
    recon[k] = static_cast<std::uint8_t>(k * 13);
  }
  detection::EmergencyDetector corridor_detector;
  (void)corridor_detector.configure(rule(1, true));
  double curvature = 0.0;
  const auto corridor = cli::summarize(time_us(
      [&] {
        curvature = curvature > 0.05 ? -0.05 : curvature + 0.001;
        const double e = detection::region_reconstruction_error(frame, recon, masks.for_curvature(curvature)).value();
        sink = corridor_detector.step(e * 1e-3).value().fired;
      },
      plan));
  detection::NominalBaseline baseline_table;
  std::vector<double> centre(300, 30.0), spread(300, 2.0);
  (void)baseline_table.configure(0.0, 1.0, centre, spread);
  detection::EmergencyDetector residual_detector;
  double s_m = 0.0;
  const auto residual = cli::summarize(time_us(
      [&] {
        s_m = s_m > 299.0 ? 0.0 : s_m + 0.27;
        sink = residual_detector.step(baseline_table.residual(errors[next++ & 4095], s_m).value()).value().fired;
      },
      plan));
  double variant_allocs = 0.0;
  {
    test::AllocationScope scope;
    for (int i = 0; i < 10000; ++i) {
      const double e = detection::region_reconstruction_error(frame, recon, masks.for_curvature(0.01 * (i % 10))).value();
      sink = corridor_detector.step(e * 1e-3).value().fired;
      sink = residual_detector.step(baseline_table.residual(errors[next++ & 4095], i * 0.1).value()).value().fired;
    }
    variant_allocs = static_cast<double>(scope.allocations());
  }

  const auto step = cli::summarize(step_us);
  const auto base = cli::summarize(baseline_us);
  Report report("detect");
  report.add_timing("step_us", step, "detector step, us");
  report.add_timing("baseline_qr_us", base, "naive QR refit per step, us");
  report.add("speedup_vs_qr_p50", base.median / step.median, "baseline median / step median");
  report.add("allocs_per_step", allocs_per_step, "heap allocations per detector step");
  report.add("target_step_us_p50", 1.0, "issue target: median <= 1 us");
  for (std::size_t i = 0; i < std::size(variants); ++i)
    report.add_timing(std::string(variants[i].name) + "_us", variant_summaries[i], std::string(variants[i].name) + " step, us");
  report.add_timing("corridor_persist3of3_us", corridor, "corridor e_t (mask picked, summed) + 3 of 3 step, us");
  report.add_timing("baseline_residual_us", residual, "nominal baseline residual + paper step, us");
  report.add("corridor_over_paper_p50", corridor.median / step.median, "corridor tick / paper step, medians");
  report.add("variant_allocs", variant_allocs, "heap allocations in 10,000 corridor and baseline steps");
  report.add("target_variant_us", 5.0, "issue 28: every variant's tick <= 5 us");
  report.add("samples", static_cast<double>(plan.samples));
  report.add("batch", static_cast<double>(plan.batch));
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
