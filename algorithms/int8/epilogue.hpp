#pragma once
// The element-wise work around the GEMMs, in loops simple enough to vectorise: requantising
// int32 accumulators into stored uint8 activations, and a transposed convolution's scatter-add
// of one input row's tap products into its output windows. On x86-64 each is compiled for
// AVX-512, AVX2 and baseline and chosen by the loader at run time (GCC's target_clones); the
// integer results are the same whichever runs.

#include <cstddef>
#include <cstdint>

namespace erm::int8 {

// Per-channel requantisation parameters, split into arrays (one load each: vectorisable).
// left/right: the multiplier's shift as max(shift, 0) and max(-shift, 0).
struct ChannelRequant {
  const std::int32_t* bias;
  const std::int32_t* multiplier;  // in [2^30, 2^31) or 0 (the loader guarantees it)
  const std::int32_t* left;
  const std::int32_t* right;
};

// out[c] = requantize(acc[c] + bias[c], {multiplier[c], shift[c]}, zero_point, lo, 127) + 128
// for c < channels: requantize.hpp's arithmetic, bit for bit, without its branch for the one
// overflow case (both operands INT32_MIN), which a valid multiplier excludes.
void requantize_channels(const std::int32_t* acc, const ChannelRequant& q, std::int32_t zero_point, std::int32_t lo,
                         std::size_t channels, std::uint8_t* out) noexcept;

// One input row of a transposed convolution: products[ix][(ky, kx, o)] (taps = kernel^2 x
// channels per pixel) added to acc at output (row ky relative to `acc_row`, column
// stride * ix + kx), channel o. acc_row points at output row stride * iy.
void scatter_taps(const std::int32_t* products, int row_pixels, int kernel, int stride, int out_size,
                  std::size_t channels, std::int32_t* acc_row) noexcept;

}  // namespace erm::int8
