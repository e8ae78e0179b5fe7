#pragma once
// e^x for x <= 0, written out so that loops over many kernel evaluations vectorise (glibc's
// exp is a scalar call GCC cannot vectorise without -ffast-math) and so that every platform
// computes the same bits (x86 and aarch64 runs repeat exactly).
//
// Cody-Waite reduction x = n ln2 + r, |r| <= ln2 / 2, then e^r by its Taylor series to degree
// 13 (truncation < 5e-18 relative) and 2^n assembled in the exponent bits. Branch-free.
// Accuracy: within 2 ulp of the exact value (tested against std::exp). Below -708 the result
// would be subnormal; it is returned as 0, which the kernels treat as "no correlation".

#include <bit>
#include <cstdint>

namespace erm::gp {

inline double exp_nonpositive(double x) noexcept {
  constexpr double kLowest = -708.0;
  constexpr double kLog2e = 1.4426950408889634074;
  constexpr double kLn2High = 6.93147180369123816490e-01;  // 32 trailing zero bits: n * it is exact
  constexpr double kLn2Low = 1.90821492927058770002e-10;
  constexpr double kRoundShift = 0x1.8p52;  // adding 1.5 * 2^52 rounds to an integer

  // Plain selects, not std::clamp: GCC if-converts these into vector min/blend instructions,
  // while the reference-returning std::clamp leaves control flow that blocks vectorisation.
  const double clamped = x < kLowest ? kLowest : (x > 0.0 ? 0.0 : x);
  const double shifted = clamped * kLog2e + kRoundShift;
  const double n = shifted - kRoundShift;
  const double r = (clamped - n * kLn2High) - n * kLn2Low;

  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;

  // The integer n sits in the low mantissa bits of `shifted`; 2^n has exponent field n + 1023.
  const std::int64_t n_int = std::bit_cast<std::int64_t>(shifted) - std::bit_cast<std::int64_t>(kRoundShift);
  const double two_to_n = std::bit_cast<double>((n_int + 1023) << 52);
  return x < kLowest ? 0.0 : p * two_to_n;
}

}  // namespace erm::gp
