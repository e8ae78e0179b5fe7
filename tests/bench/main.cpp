// erm-bench: every timing benchmark of the project behind one executable. Timing lives here,
// never in pass/fail tests: these machines are shared and noisy.

#include "runtime/host/cli/subcommands.hpp"
#include "tests/bench/commands.hpp"

int main(int argc, char** argv) {
  static constexpr erm::cli::Subcommand kBenches[] = {
      {"detect", erm::bench::detect_bench, "emergency-detector step (target: median <= 1 us)"},
      {"bo", erm::bench::bo_bench, "GP-UCB responder step at n = 0..29 (target at n = 29: median <= 20 us)"},
      {"sim", erm::bench::sim_bench, "camera frame and simulation step (targets: 0.5 ms, 1 ms)"},
      {"vae", erm::bench::vae_bench, "float VAE inference on one frame, one thread"},
      {"train", erm::bench::train_bench, "VAE training throughput (target: >= 300 images/s)"},
      {"tick", erm::bench::tick_bench, "the firmware's whole tick at n = 29 (target: p99 <= 1 ms)"},
  };
  return erm::cli::run_subcommands(
      "erm-bench", "Repeated timed runs after warm-up; prints median, p99 and max (--json for machines).",
      kBenches, argc, argv);
}
