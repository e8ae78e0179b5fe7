// erm-bench vae: VAE inference on one frame (encode + decode + e_t), single thread: int8 with
// the best kernel this CPU runs, int8 with the scalar reference, and float; plus one plain
// Eigen GEMM with the same multiply-accumulate count, i.e. what this machine's float GEMM
// achieves at a friendly shape. Ratios are between figures of the same run.
//
// erm-bench train: training throughput (forward, backward, Adam) in images per second with
// the trainer's threads, against the same with one thread.

#include <Eigen/Core>
#include <memory>

#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/int8/quantizer.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "algorithms/vae/parameters.hpp"
#include "algorithms/vae/vae_trainer.hpp"
#include "hal/base/split_mix.hpp"
#include "runtime/host/cli/args.hpp"
#include "tests/bench/commands.hpp"
#include "tests/bench/report.hpp"
#include "tests/bench/timing.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::bench {
namespace {

std::vector<float> initial_parameters() {
  std::vector<float> p(vae::kParameterCount);
  vae::initialise_parameters(p, 1);
  return p;
}

// Frames with some structure (the arithmetic does not depend on content; this keeps ReLUs
// and the sigmoid in their usual regimes).
std::vector<hal::Image> frames(std::size_t count) {
  std::vector<hal::Image> out(count);
  base::SplitMix64 rng(9);
  for (auto& f : out)
    for (std::size_t k = 0; k < hal::kImageValues; ++k)
      f.pixels[k] = static_cast<std::uint8_t>(96 + (k / 192) % 64 + rng.next() % 32);
  return out;
}

}  // namespace

int vae_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench vae", "Times VAE inference on one frame (encode, decode, e_t), one thread: int8 and float.");
  args.option("samples", "N", "timed frames", "300").option("warmup", "N", "untimed frames first", "20").flag("json", "print JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  TimingPlan plan;
  plan.samples = static_cast<std::size_t>(args.get_int("samples", 5, 1'000'000));
  plan.warmup_calls = static_cast<std::size_t>(args.get_int("warmup", 0, 1'000'000));

  const auto input = frames(8);
  auto model = std::make_unique<vae::FloatVae>(initial_parameters());
  std::size_t next = 0;
  volatile double sink = 0.0;
  const auto float_ms = time_us([&] { sink = model->reconstruction_error(input[next++ % 8]).value(); }, plan);
  double allocs = 0.0;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 20; ++k) sink = model->reconstruction_error(input[next++ % 8]).value();
    allocs = static_cast<double>(scope.allocations()) / 20.0;
  }

  std::vector<const unsigned char*> calibration;
  for (const auto& f : input) calibration.push_back(f.pixels.data());
  const int8::Int8Model quantized = int8::quantize(model->parameters(), calibration).model;
  auto fast = std::make_unique<int8::Int8Vae>(quantized);
  auto reference = std::make_unique<int8::Int8Vae>(quantized, int8::KernelIsa::reference);
  const auto int8_us = time_us([&] { sink = fast->reconstruction_error(input[next++ % 8]).value(); }, plan);
  TimingPlan reference_plan = plan;
  reference_plan.samples = std::max<std::size_t>(5, plan.samples / 20);
  reference_plan.warmup_calls = 1;
  const auto reference_us = time_us([&] { sink = reference->reconstruction_error(input[next++ % 8]).value(); }, reference_plan);
  double int8_allocs = 0.0;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 20; ++k) sink = fast->reconstruction_error(input[next++ % 8]).value();
    int8_allocs = static_cast<double>(scope.allocations()) / 20.0;
  }

  // Baseline: C (256 x 256) = A (256 x K) B (K x 256) with K chosen for the VAE's MAC count.
  constexpr std::size_t kMacs = vae::total_macs();
  const Eigen::Index k = static_cast<Eigen::Index>(kMacs / (256 * 256));
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(256, k), b = Eigen::MatrixXf::Random(k, 256);
  Eigen::MatrixXf c(256, 256);
  const auto gemm_us = time_us([&] { c.noalias() = a * b; sink = c(0, 0); }, plan);

  auto to_ms = [](std::vector<double> us) {
    for (auto& v : us) v /= 1000.0;
    return cli::summarize(std::move(us));
  };
  const auto f = to_ms(float_ms);
  const auto i8 = to_ms(int8_us);
  const auto ref = to_ms(reference_us);
  const auto g = to_ms(gemm_us);
  const double macs = static_cast<double>(kMacs);
  Report report("vae");
  report.add_timing("int8_ms", i8, "int8 encode + decode + e_t, kernel " + std::string(int8::to_string(fast->isa())) + ", ms");
  report.add_timing("int8_reference_ms", ref, "int8 with the scalar reference kernel, ms");
  report.add_timing("float_ms", f, "float encode + decode + e_t, ms");
  report.add_timing("baseline_gemm_ms", g, "one Eigen GEMM with the same MAC count, ms");
  report.add("macs", macs, "multiply-accumulates per frame");
  report.add("int8_gops", 2.0 * macs / (i8.median * 1e6), "at the median, 2 ops per MAC");
  report.add("float_gops", 2.0 * macs / (f.median * 1e6), "at the median, 2 ops per MAC");
  report.add("int8_speedup_vs_float_p50", f.median / i8.median, "float median / int8 median (target >= 3)");
  report.add("int8_speedup_vs_reference_p50", ref.median / i8.median, "reference-kernel median / int8 median");
  report.add("int8_allocs_per_frame", int8_allocs, "heap allocations per int8 inference");
  report.add("target_int8_ms_p50", 0.4, "issue target: int8 median <= 0.4 ms");
  report.add("baseline_gemm_gops", 2.0 * macs / (g.median * 1e6), "the GEMM's, same run");
  report.add("float_vs_gemm_p50", g.median / f.median, "baseline median / float median (1 = GEMM speed)");
  report.add("float_allocs_per_frame", allocs, "heap allocations per float inference");
  report.add("samples", static_cast<double>(plan.samples));
  report.print(args.given("json"));
  return 0;
}

int train_bench(int argc, const char* const* argv) {
  cli::Args args("erm-bench train",
                 "Training throughput: batches of 32 through forward, backward and Adam, with the\n"
                 "trainer's threads and with one (the baseline), images per second.");
  // Builder chains are wrapped by hand: with no column limit clang-format would join them.
  // clang-format off
  args.option("batches", "N", "timed batches per setting", "12").option("batch", "B", "images per batch", "32")
      .option("threads", "T", "threads of the measured setting", "2").flag("json", "print JSON");
  // clang-format on
  if (!args.parse(argc, argv, 2)) return 0;
  const auto batches = static_cast<std::size_t>(args.get_int("batches", 1, 100'000));
  const auto batch = static_cast<int>(args.get_int("batch", 1, 4096));
  const auto threads = static_cast<unsigned>(args.get_int("threads", 1, 64));

  const auto input = frames(static_cast<std::size_t>(batch));
  std::vector<const unsigned char*> ptrs;
  for (const auto& f : input) ptrs.push_back(f.pixels.data());
  auto measure = [&](unsigned t) {
    vae::TrainerConfig config;
    config.batch = batch;
    config.threads = t;
    vae::VaeTrainer trainer(config, initial_parameters());
    TimingPlan plan;
    plan.warmup_calls = 1;
    plan.samples = batches;
    return cli::summarize(time_us([&] { trainer.train_batch(ptrs); }, plan));
  };
  const auto many = measure(threads);
  const auto one = measure(1);
  const double per_batch = static_cast<double>(batch) * 1e6;
  Report report("train");
  report.add("images_per_s", per_batch / many.median, "at the median batch time, " + std::to_string(threads) + " threads");
  report.add("images_per_s_1thread", per_batch / one.median, "baseline: one thread, same run");
  report.add("thread_speedup", one.median / many.median, "one-thread median / threaded median");
  report.add("batch_ms_p50", many.median / 1000.0, "forward + backward + Adam per batch, ms");
  report.add("batch_ms_p99", many.p99 / 1000.0);
  report.add("batch_ms_max", many.max / 1000.0);
  report.add("target_images_per_s", 300.0, "issue target");
  report.add("batch", batch);
  report.add("batches", static_cast<double>(batches));
  report.print(args.given("json"));
  return 0;
}

}  // namespace erm::bench
