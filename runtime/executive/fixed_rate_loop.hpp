#pragma once
// The fixed-rate scheduler: one periodic task released on absolute period boundaries of a
// hal::Clock (20 Hz by default). With the POSIX clock it sleeps to each boundary; with the
// simulated clock it jumps there (lockstep), so the same loop runs in real time and as fast as
// the CPU allows.
//
// Overrun policy: a tick that ends after the next release has overrun. The loop does not try
// to catch up with back-to-back ticks (that would run the tick on stale, bunched-up inputs);
// it skips to the first period boundary not yet passed and counts the releases it skipped.
// Ending exactly on the next release is not an overrun. Releases stay on the grid
// first_release + k * period, so timing never drifts.

#include <atomic>
#include <chrono>
#include <cstdint>

#include "hal/base/status.hpp"
#include "hal/ports/clock.hpp"

namespace erm::executive {

struct TickTiming {
  std::uint64_t index = 0;            // 0, 1, ... ticks run by this loop
  hal::TimePoint release{};           // the period boundary this tick was released at
  hal::TimePoint start{};             // when it started (>= release; later if the wake-up was late)
  hal::TimePoint end{};               // when the task returned
  std::uint64_t skipped = 0;          // releases skipped after this tick (0 unless it overran)
  std::uint64_t deadline_misses = 0;  // earlier ticks of this loop that ended after their deadline
};

class PeriodicTask {
 public:
  virtual void run(const TickTiming& timing) noexcept = 0;  // `end` is not yet known

 protected:
  ~PeriodicTask() = default;
};

struct LoopStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;        // ticks that ended after the next release
  std::uint64_t missed_periods = 0;  // releases skipped because of overruns
  hal::Duration last_compute{};      // end - start of the last tick
  hal::Duration max_compute{};
};

class FixedRateLoop {
 public:
  static constexpr hal::Duration kDefaultPeriod = hal::kTickPeriod;

  explicit FixedRateLoop(hal::Clock& clock, hal::Duration period = kDefaultPeriod) noexcept;

  // invalid_argument (nothing changed) unless period > 0.
  base::Status set_period(hal::Duration period) noexcept;
  hal::Duration period() const noexcept { return period_; }

  // The first release: now (start) or a given instant; also clears the statistics. A loop
  // that was never started starts at its first run_once(). A pending stop request stays.
  void start() noexcept { start_at(clock_.now()); }
  void start_at(hal::TimePoint first_release) noexcept;

  // Sleeps until the next release, runs the task once, applies the overrun policy.
  TickTiming run_once(PeriodicTask& task) noexcept;

  // Runs ticks until `max_ticks` have run (0: no limit) or a stop is requested; returns the
  // number run by this call.
  std::uint64_t run(PeriodicTask& task, std::uint64_t max_ticks) noexcept;

  // Async-signal-safe: run() returns after the tick in progress, and at once until cleared.
  void request_stop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }
  void clear_stop() noexcept { stop_requested_.store(false, std::memory_order_relaxed); }

  hal::TimePoint next_release() const noexcept { return next_release_; }
  const LoopStats& stats() const noexcept { return stats_; }

 private:
  hal::Clock& clock_;
  hal::Duration period_;
  hal::TimePoint next_release_{};
  bool started_ = false;
  std::atomic<bool> stop_requested_{false};
  LoopStats stats_{};
};

}  // namespace erm::executive
