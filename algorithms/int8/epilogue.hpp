#pragma once
// The element-wise work around the GEMMs, in loops simple enough to vectorise: requantising
// int32 accumulators into stored uint8 activations, and a transposed convolution's scatter-add
// of one input pixel's tap products into its output window. On x86-64 each is compiled for
// AVX-512, AVX2 and baseline, chosen by the loader at run time (GCC's target_clones): the
// integer results are the same whichever runs.

#include <cstddef>
#include <cstdint>

#include "algorithms/int8/requantize.hpp"

namespace erm::int8 {

// out[c] = requantize(acc[c] + bias[c], m[c], zero_point, lo, 127) + 128, for c < channels.
void requantize_channels(const std::int32_t* acc, const std::int32_t* bias, const QuantizedMultiplier* m,
                         std::int32_t zero_point, std::int32_t lo, std::size_t channels, std::uint8_t* out) noexcept;

// acc[o] += products[o] for o < channels.
void accumulate(const std::int32_t* products, std::size_t channels, std::int32_t* acc) noexcept;

}  // namespace erm::int8
