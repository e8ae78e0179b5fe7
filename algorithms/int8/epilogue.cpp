#include "algorithms/int8/epilogue.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define ERM_INT8_CLONES [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define ERM_INT8_CLONES
#endif

namespace erm::int8 {

ERM_INT8_CLONES
void requantize_channels(const std::int32_t* acc, const std::int32_t* bias, const QuantizedMultiplier* m,
                         std::int32_t zero_point, std::int32_t lo, std::size_t channels, std::uint8_t* out) noexcept {
  for (std::size_t c = 0; c < channels; ++c)
    out[c] = static_cast<std::uint8_t>(requantize(acc[c] + bias[c], m[c], zero_point, lo, 127) + 128);
}

ERM_INT8_CLONES
void accumulate(const std::int32_t* products, std::size_t channels, std::int32_t* acc) noexcept {
  for (std::size_t o = 0; o < channels; ++o) acc[o] += products[o];
}

}  // namespace erm::int8
