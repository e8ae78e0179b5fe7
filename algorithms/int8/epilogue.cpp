#include "algorithms/int8/epilogue.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define ERM_INT8_CLONES [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define ERM_INT8_CLONES
#endif

namespace erm::int8 {

ERM_INT8_CLONES
void requantize_channels(const std::int32_t* acc, const ChannelRequant& q, std::int32_t zero_point, std::int32_t lo,
                         std::size_t channels, std::uint8_t* out) noexcept {
  const std::int32_t* bias = q.bias;
  const std::int32_t* multiplier = q.multiplier;
  const std::int32_t* left = q.left;
  const std::int32_t* right = q.right;
  for (std::size_t c = 0; c < channels; ++c) {
    const auto x = static_cast<std::int32_t>(static_cast<std::uint32_t>(acc[c] + bias[c]) << left[c]);
    // saturating_rounding_doubling_high_mul
    const std::int64_t ab = static_cast<std::int64_t>(x) * multiplier[c];
    const std::int64_t nudge = ab >= 0 ? (1LL << 30) : (1 - (1LL << 30));
    const auto high = static_cast<std::int32_t>((ab + nudge) / (1LL << 31));
    // rounding_divide_by_pot
    const auto mask = static_cast<std::int32_t>((1u << right[c]) - 1u);
    const std::int32_t remainder = high & mask;
    const std::int32_t threshold = (mask >> 1) + (high < 0 ? 1 : 0);
    std::int32_t v = (high >> right[c]) + (remainder > threshold ? 1 : 0) + zero_point;
    v = v < lo ? lo : v;
    v = v > 127 ? 127 : v;
    out[c] = static_cast<std::uint8_t>(v + 128);
  }
}

ERM_INT8_CLONES
void scatter_taps(const std::int32_t* products, int row_pixels, int kernel, int stride, int out_size,
                  std::size_t channels, std::int32_t* acc_row) noexcept {
  // A kernel row's taps (kx = 0..kernel-1, all channels) land on consecutive output pixels,
  // and both sides keep channels innermost: one run of kernel x channels values per (ix, ky).
  const std::size_t taps = static_cast<std::size_t>(kernel * kernel) * channels;
  const std::size_t run = static_cast<std::size_t>(kernel) * channels;
  for (int ix = 0; ix < row_pixels; ++ix) {
    const std::int32_t* d = products + static_cast<std::size_t>(ix) * taps;
    for (int ky = 0; ky < kernel; ++ky) {
      const std::int32_t* src = d + static_cast<std::size_t>(ky) * run;
      std::int32_t* acc = acc_row + static_cast<std::size_t>(ky * out_size + stride * ix) * channels;
      for (std::size_t t = 0; t < run; ++t) acc[t] += src[t];
    }
  }
}

}  // namespace erm::int8
