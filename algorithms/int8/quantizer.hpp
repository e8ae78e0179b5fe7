#pragma once
// Post-training static quantisation of the float VAE (METHOD.md section 3's network, trained by
// erm-model train) into the int8 model of int8_model.hpp. Host-side: runs the float network on
// calibration frames to find each layer's output range.
//
// Ranges: `percentile` = 1 takes min/max over every calibration value; below 1, each bound is
// that quantile of the layer's values (clipping rare outliers for finer steps elsewhere). ReLU
// outputs are [0, hi] with zero point -128; fc_mu and deconv4's pre-sigmoid get asymmetric
// [lo, hi] containing 0. Weights: symmetric per output channel, max |w| / 127.

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/int8/int8_model.hpp"

namespace erm::int8 {

struct QuantizeOptions {
  double percentile = 1.0;  // in (0.9, 1]
  int batch = 32;           // frames per float forward pass
};

struct CalibrationRange {
  double lo = 0.0, hi = 0.0;
};

struct QuantizeResult {
  Int8Model model;
  std::array<CalibrationRange, kLayerCount> ranges{};  // per layer's output, float scale
};

// `params`: vae::kParameterCount floats; `frames`: uint8 HWC calibration frames (nominal).
QuantizeResult quantize(std::span<const float> params, std::span<const unsigned char* const> frames,
                        const QuantizeOptions& options = {});

// The float outputs of every int8 layer on one batch, in the int8 path's HWC layout (for the
// per-layer signal-to-quantisation-noise reports): out[layer] holds batch x output_count values.
std::array<std::vector<float>, kLayerCount> float_layer_outputs(std::span<const float> params,
                                                                std::span<const unsigned char* const> frames);

}  // namespace erm::int8
