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

constexpr double to_seconds(Duration d) noexcept { return std::chrono::duration<double>(d).count(); }
constexpr double to_milliseconds(Duration d) noexcept {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace erm::hal
