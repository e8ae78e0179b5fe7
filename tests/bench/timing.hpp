#pragma once
// Repeated timed runs after warm-up. Each sample times `batch` back-to-back calls on the
// monotonic clock and records the mean per call, so the ~20 ns cost of reading the clock is
// spread over the batch; with batch = 1 every call is timed alone (true tails).

#include <chrono>
#include <cstddef>
#include <vector>

namespace erm::bench {

struct TimingPlan {
  std::size_t warmup_calls = 1000;
  std::size_t samples = 10000;
  std::size_t batch = 1;
};

// Per-call times in microseconds, one per sample.
template <class Op>
std::vector<double> time_us(Op&& op, const TimingPlan& plan) {
  using Clock = std::chrono::steady_clock;
  for (std::size_t i = 0; i < plan.warmup_calls; ++i) op();
  std::vector<double> per_call_us;
  per_call_us.reserve(plan.samples);
  for (std::size_t s = 0; s < plan.samples; ++s) {
    const auto start = Clock::now();
    for (std::size_t b = 0; b < plan.batch; ++b) op();
    const auto elapsed = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    per_call_us.push_back(elapsed / static_cast<double>(plan.batch));
  }
  return per_call_us;
}

}  // namespace erm::bench
