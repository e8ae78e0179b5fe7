#pragma once
// hal::Clock on Linux: CLOCK_MONOTONIC, and absolute-deadline sleeps with
// clock_nanosleep(TIMER_ABSTIME), so a fixed-rate loop never accumulates drift: each wake-up is
// aimed at a period boundary, not at "period after whenever the last tick ended".

#include "hal/ports/clock.hpp"

namespace erm::drivers {

class PosixClock final : public hal::Clock {
 public:
  hal::TimePoint now() const noexcept override;

  // Returns at or after `deadline` (never before: interrupted sleeps are resumed); at once if
  // the deadline has passed.
  void sleep_until(hal::TimePoint deadline) noexcept override;
};

}  // namespace erm::drivers
