#include "drivers/clock/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace erm::drivers {
namespace {

constexpr std::int64_t kNanosPerSecond = 1'000'000'000;

timespec to_timespec(hal::TimePoint t) noexcept {
  const std::int64_t ns = t.time_since_epoch().count();
  if (ns <= 0) return {0, 0};  // before the clock's epoch: already in the past
  return {static_cast<time_t>(ns / kNanosPerSecond), static_cast<long>(ns % kNanosPerSecond)};
}

}  // namespace

hal::TimePoint PosixClock::now() const noexcept {
  timespec ts{};
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);  // cannot fail for CLOCK_MONOTONIC with a valid pointer
  return hal::TimePoint(hal::Duration(static_cast<std::int64_t>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec));
}

void PosixClock::sleep_until(hal::TimePoint deadline) noexcept {
  const timespec target = to_timespec(deadline);
  // With TIMER_ABSTIME a signal does not shorten the sleep: resuming aims at the same instant.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
  }
}

}  // namespace erm::drivers
