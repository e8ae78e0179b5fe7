#pragma once
// Time on the vehicle: a monotonic time line in integer nanoseconds. The clock *type* below is
// only a tag for std::chrono; reading the time is the Clock port's job (hal/ports/clock.hpp).

#include <chrono>
#include <cstdint>

namespace erm::hal {

struct MonotonicClock {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = std::chrono::duration<rep, period>;
  using time_point = std::chrono::time_point<MonotonicClock>;
  static constexpr bool is_steady = true;
};

using Duration = MonotonicClock::duration;
using TimePoint = MonotonicClock::time_point;

// The system's one tick period: 20 Hz, the paper's control rate (METHOD.md section 1). The
// firmware's loop, the simulated vehicle's step and the lockstep clock all follow it.
inline constexpr Duration kTickPeriod = std::chrono::milliseconds(50);
inline constexpr std::int64_t kTickPeriod_ms = 50;
static_assert(std::chrono::milliseconds(kTickPeriod_ms) == kTickPeriod);

constexpr double to_seconds(Duration d) noexcept { return std::chrono::duration<double>(d).count(); }
constexpr double to_milliseconds(Duration d) noexcept {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace erm::hal
