#include "drivers/clock/simulated_clock.hpp"

namespace erm::drivers {

void SimulatedClock::sleep_until(hal::TimePoint deadline) noexcept {
  ++sleeps_;
  if (deadline > now_) now_ = deadline;
}

void SimulatedClock::advance(hal::Duration elapsed) noexcept {
  if (elapsed > hal::Duration::zero()) now_ += elapsed;
}

}  // namespace erm::drivers
