#pragma once
// hal::Clock for lockstep runs (experiments, tests): time stands still until someone moves it.
// sleep_until jumps straight to the deadline, so a fixed-rate loop on this clock runs the very
// same tick code as fast as the CPU allows, and every run is reproducible to the nanosecond.
// advance() lets a test or a simulator charge time to a tick (e.g. to inject an overrun).
// Single-threaded by design: the loop and whoever advances the clock run on one thread.

#include <cstdint>

#include "hal/ports/clock.hpp"

namespace erm::drivers {

class SimulatedClock final : public hal::Clock {
 public:
  explicit SimulatedClock(hal::TimePoint start = hal::TimePoint{}) noexcept : now_(start) {}

  hal::TimePoint now() const noexcept override { return now_; }

  // Moves time to `deadline` if it lies ahead; time never goes back.
  void sleep_until(hal::TimePoint deadline) noexcept override;

  // Moves time forward by `elapsed` (negative values are ignored: the time line is monotonic).
  void advance(hal::Duration elapsed) noexcept;

  std::uint64_t sleeps() const noexcept { return sleeps_; }

 private:
  hal::TimePoint now_;
  std::uint64_t sleeps_ = 0;
};

}  // namespace erm::drivers
