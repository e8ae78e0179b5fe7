#include "runtime/executive/fixed_rate_loop.hpp"

#include <algorithm>

namespace erm::executive {

FixedRateLoop::FixedRateLoop(hal::Clock& clock, hal::Duration period) noexcept
    : clock_(clock), period_(period > hal::Duration::zero() ? period : kDefaultPeriod) {}

base::Status FixedRateLoop::set_period(hal::Duration period) noexcept {
  if (period <= hal::Duration::zero()) return base::Status::invalid_argument;
  period_ = period;
  return base::Status::ok;
}

void FixedRateLoop::start_at(hal::TimePoint first_release) noexcept {
  next_release_ = first_release;
  started_ = true;
  stats_ = {};
}

TickTiming FixedRateLoop::run_once(PeriodicTask& task) noexcept {
  if (!started_) start();
  TickTiming timing;
  timing.index = stats_.ticks;
  timing.release = next_release_;
  timing.deadline_misses = stats_.overruns;
  clock_.sleep_until(timing.release);
  timing.start = clock_.now();
  task.run(timing);
  timing.end = clock_.now();

  const hal::Duration compute = timing.end - timing.start;
  stats_.last_compute = compute;
  stats_.max_compute = std::max(stats_.max_compute, compute);
  ++stats_.ticks;

  // The next release is the first boundary release + k * period (k >= 1) not before `end`.
  std::int64_t k = 1;
  if (timing.end > timing.release + period_) {
    const hal::Duration late = timing.end - timing.release;
    k = (late.count() + period_.count() - 1) / period_.count();  // ceil(late / period) >= 2
    ++stats_.overruns;
    timing.skipped = static_cast<std::uint64_t>(k - 1);
    stats_.missed_periods += timing.skipped;
  }
  next_release_ = timing.release + k * period_;
  return timing;
}

std::uint64_t FixedRateLoop::run(PeriodicTask& task, std::uint64_t max_ticks) noexcept {
  std::uint64_t ran = 0;
  while ((max_ticks == 0 || ran < max_ticks) && !stop_requested_.load(std::memory_order_relaxed)) {
    (void)run_once(task);
    ++ran;
  }
  return ran;
}

}  // namespace erm::executive
