#pragma once
// A fixed histogram of durations for the firmware's own figures (capture-to-bus latency): 10 µs
// bins up to 200 ms and one bin above, the maximum kept exactly. Adding is O(1) and allocates
// nothing, so it can sit on the tick path; percentiles are read at the end (to the bin's upper
// edge: a figure is never reported lower than it was).

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>

#include "hal/types/time.hpp"

namespace erm::ecu {

class LatencyHistogram {
 public:
  static constexpr hal::Duration kBinWidth = std::chrono::microseconds(10);
  static constexpr std::size_t kBins = 20000;  // 200 ms

  void add(hal::Duration latency) noexcept {
    const auto bin = latency < hal::Duration::zero() ? 0 : static_cast<std::size_t>(latency / kBinWidth);
    ++bins_[std::min(bin, kBins)];
    max_ = count_ == 0 ? latency : std::max(max_, latency);
    ++count_;
  }

  std::uint64_t count() const noexcept { return count_; }
  hal::Duration max() const noexcept { return max_; }

  // The upper edge of the bin holding the q-quantile (0 < q <= 1), capped at the maximum;
  // zero when empty.
  hal::Duration quantile(double q) const noexcept {
    if (count_ == 0) return hal::Duration::zero();
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_) + 0.999999);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i <= kBins; ++i) {
      seen += bins_[i];
      if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(max_, kBinWidth * static_cast<std::int64_t>(i + 1));
    }
    return max_;
  }

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  hal::Duration max_{};
};

}  // namespace erm::ecu
