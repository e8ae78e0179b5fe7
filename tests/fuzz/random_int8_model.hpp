#pragma once
// A random Int8Model that the blob loader accepts, from a seed: the unit test's round trips and
// the fuzzer's base blob. Values cover the valid ranges, edges included (zero points -128 and
// 127, weights -127 and 127, shifts -31 and positive ones, the 0 multiplier).

#include <cmath>
#include <cstdint>

#include "algorithms/int8/model_blob.hpp"
#include "hal/base/split_mix.hpp"

namespace erm::int8::testing {

inline Int8Model random_valid_model(std::uint64_t seed) {
  base::SplitMix64 rng(seed);
  const auto in_range = [&](std::int64_t lo, std::int64_t hi) {  // uniform on [lo, hi]
    return lo + static_cast<std::int64_t>(rng.next() % static_cast<std::uint64_t>(hi - lo + 1));
  };
  Int8Model m;
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    auto& layer = m.layers[l];
    const auto channels = static_cast<std::size_t>(kLayers[l].out_channels());
    layer.output.scale = static_cast<float>(std::ldexp(1.0 + rng.uniform(), static_cast<int>(in_range(-12, 0))));
    layer.output.zero_point = l == 0 ? -128 : l == 1 ? 127
                                                     : static_cast<std::int32_t>(in_range(-128, 127));
    layer.weight_scales.resize(channels);
    layer.bias.resize(channels);
    layer.multipliers.resize(channels);
    for (std::size_t c = 0; c < channels; ++c) {
      layer.weight_scales[c] = static_cast<float>(std::ldexp(1.0 + rng.uniform(), static_cast<int>(in_range(-16, 0))));
      const std::int64_t kind = in_range(0, 15);
      if (kind == 0) {
        layer.multipliers[c] = {0, 0};  // a real multiplier of 0
      } else {
        const int shift = kind == 1 ? -31 : kind == 2 ? 1
                                                      : static_cast<int>(in_range(-20, 0));
        layer.multipliers[c] = {static_cast<std::int32_t>(in_range(std::int64_t{1} << 30, (std::int64_t{1} << 31) - 1)), shift};
      }
      // Small enough for any shift used above: (|bias| + max_abs_dot) * 2 < 2^31 on every layer.
      layer.bias[c] = static_cast<std::int32_t>(in_range(-(1 << 24), 1 << 24));
    }
    layer.weights.resize(kLayers[l].weight_count());
    for (auto& w : layer.weights) w = static_cast<std::int8_t>(in_range(-127, 127));
  }
  // TFLite's table: round(255 * sigmoid(x)) over the int8 input grid, non-decreasing.
  const double out_scale = static_cast<double>(m.layers[kOutputLayer].output.scale);
  const double out_zp = m.layers[kOutputLayer].output.zero_point;
  for (int i = 0; i < 256; ++i) {
    const double x = (i - 128 - out_zp) * out_scale * 64.0;
    m.sigmoid_table[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::lround(255.0 / (1.0 + std::exp(-x))));
  }
  return m;
}

}  // namespace erm::int8::testing
