#pragma once
// SplitMix64 (Steele, Lea & Flood 2014): a tiny, fast generator with a defined output on every
// platform, unlike std::uniform_real_distribution, so seeded runs repeat bit for bit on x86
// and aarch64 alike.

#include <cstdint>

namespace erm::base {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}

  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E37'79B9'7F4A'7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58'476D'1CE4'E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D0'49BB'1331'11EBULL;
    return z ^ (z >> 31);
  }

  // Uniform on [0, 1): the top 53 bits.
  constexpr double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace erm::base
