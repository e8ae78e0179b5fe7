#pragma once
// Clock port: the monotonic time line and the one place the executive may wait. The POSIX
// driver sleeps on CLOCK_MONOTONIC; the simulated driver jumps to the deadline at once
// (lockstep), so the same tick code runs in real time and as fast as the CPU allows.

#include "hal/types/time.hpp"

namespace erm::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimePoint now() const noexcept = 0;
  virtual void sleep_until(TimePoint deadline) noexcept = 0;
};

}  // namespace erm::hal
