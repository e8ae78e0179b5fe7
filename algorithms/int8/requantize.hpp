#pragma once
// The integer arithmetic of TFLite's int8 scheme (gemmlowp's fixed-point primitives), which
// defines our int8 kernels' results bit for bit on every CPU:
//
//   real multiplier M = input_scale * weight_scale / output_scale  (0 < M < 1 here)
//   M ~ q * 2^shift with q an int32 in [2^30, 2^31) read as Q0.31
//   requantize(acc) = RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(acc << max(shift, 0), q),
//                                         max(-shift, 0))
//
// Both roundings are half away from zero, as TFLite's reference kernels.

#include <cmath>
#include <cstdint>
#include <limits>

namespace erm::int8 {

struct QuantizedMultiplier {
  std::int32_t multiplier = 0;  // Q0.31, in [2^30, 2^31) unless the real multiplier is 0
  int shift = 0;                // power of two: > 0 shifts left before the multiply
};

// TFLite's QuantizeMultiplier: frexp, then round the mantissa to 31 bits.
inline QuantizedMultiplier quantize_multiplier(double real) noexcept {
  if (!(real > 0.0)) return {};
  int shift = 0;
  const double mantissa = std::frexp(real, &shift);  // in [0.5, 1)
  auto q = static_cast<std::int64_t>(std::llround(mantissa * static_cast<double>(1LL << 31)));
  if (q == (1LL << 31)) {
    q /= 2;
    ++shift;
  }
  if (shift < -31) return {};
  return {static_cast<std::int32_t>(q), shift};
}

constexpr std::int32_t saturating_rounding_doubling_high_mul(std::int32_t a, std::int32_t b) noexcept {
  if (a == std::numeric_limits<std::int32_t>::min() && b == std::numeric_limits<std::int32_t>::min())
    return std::numeric_limits<std::int32_t>::max();
  const std::int64_t ab = static_cast<std::int64_t>(a) * static_cast<std::int64_t>(b);
  const std::int64_t nudge = ab >= 0 ? (1LL << 30) : (1 - (1LL << 30));
  return static_cast<std::int32_t>((ab + nudge) / (1LL << 31));
}

constexpr std::int32_t rounding_divide_by_pot(std::int32_t x, int exponent) noexcept {
  const std::int32_t mask = static_cast<std::int32_t>((1LL << exponent) - 1);
  const std::int32_t remainder = x & mask;
  const std::int32_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
  return (x >> exponent) + (remainder > threshold ? 1 : 0);
}

constexpr std::int32_t multiply_by_quantized_multiplier(std::int32_t x, QuantizedMultiplier m) noexcept {
  const int left = m.shift > 0 ? m.shift : 0;
  const int right = m.shift > 0 ? 0 : -m.shift;
  return rounding_divide_by_pot(
      saturating_rounding_doubling_high_mul(static_cast<std::int32_t>(static_cast<std::uint32_t>(x) << left), m.multiplier),
      right);
}

// One output value: zero point + requantized accumulator, clamped to [lo, hi] (ReLU is lo = the
// zero point of real 0).
constexpr std::int8_t requantize(std::int32_t acc, QuantizedMultiplier m, std::int32_t output_zero_point,
                                 std::int32_t lo, std::int32_t hi) noexcept {
  std::int32_t v = multiply_by_quantized_multiplier(acc, m) + output_zero_point;
  v = v < lo ? lo : v;
  v = v > hi ? hi : v;
  return static_cast<std::int8_t>(v);
}

}  // namespace erm::int8
