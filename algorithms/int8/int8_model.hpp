#pragma once
// The VAE quantised in TFLite's int8 scheme, as the firmware runs it (z = mu: fc_logsigma is not
// part of it):
//   input        uint8 pixels p -> int8 q = p - 128, i.e. scale 1/255, zero point -128
//   each layer   int8 weights, symmetric per output channel, scale s_w[c] = max|W[c]| / 127;
//                int32 bias = round(b / (s_in * s_w[c])); output int8 with its own scale and zero
//                point; M[c] = s_in * s_w[c] / s_out as multiplier and shift (requantize.hpp)
//   ReLU         the clamp's lower bound at the output zero point (real 0)
//   output       deconv4's int8 pre-activation -> 256-entry sigmoid table -> uint8 pixels
//
// Tensors are stored as the PyTorch port lays them out (conv [out, in, kH, kW], transposed conv
// [in, out, kH, kW], linear [out, in]); the kernels reorder them once at load.

#include <array>
#include <cstdint>
#include <vector>

#include "algorithms/int8/requantize.hpp"
#include "algorithms/vae/vae_architecture.hpp"

namespace erm::int8 {

enum class LayerKind : std::uint8_t { conv = 1,
                                      deconv = 2,
                                      dense = 3 };

// The firmware's int8 layer sequence: conv1..4, fc_mu, fc1, deconv1..4.
inline constexpr std::size_t kLayerCount = 10;

struct LayerShape {
  LayerKind kind = LayerKind::conv;
  vae::ConvLayer conv{};    // conv, deconv
  vae::DenseLayer dense{};  // dense
  bool relu = true;

  constexpr int out_channels() const { return kind == LayerKind::dense ? dense.out_features : conv.out_channels; }
  constexpr std::size_t weight_count() const { return kind == LayerKind::dense ? dense.weight_count() : conv.weight_count(); }
  // Values of the layer's output tensor.
  constexpr std::size_t output_count() const {
    return kind == LayerKind::dense ? static_cast<std::size_t>(dense.out_features)
                                    : static_cast<std::size_t>(conv.out_channels * conv.out_pixels());
  }
};

inline constexpr std::array<LayerShape, kLayerCount> kLayers{{
    {LayerKind::conv, vae::kEncoderConvs[0], {}, true},
    {LayerKind::conv, vae::kEncoderConvs[1], {}, true},
    {LayerKind::conv, vae::kEncoderConvs[2], {}, true},
    {LayerKind::conv, vae::kEncoderConvs[3], {}, true},
    {LayerKind::dense, {}, vae::kFcMu, false},
    {LayerKind::dense, {}, vae::kFc1, true},
    {LayerKind::deconv, vae::kDecoderDeconvs[0], {}, true},
    {LayerKind::deconv, vae::kDecoderDeconvs[1], {}, true},
    {LayerKind::deconv, vae::kDecoderDeconvs[2], {}, true},
    {LayerKind::deconv, vae::kDecoderDeconvs[3], {}, false},
}};
inline constexpr std::size_t kMuLayer = 4;      // fc_mu: its output is the latent
inline constexpr std::size_t kOutputLayer = 9;  // deconv4: pre-sigmoid

struct ActivationQuant {
  float scale = 1.0f;
  std::int32_t zero_point = 0;  // in [-128, 127]
};

inline constexpr ActivationQuant kInputQuant{1.0f / 255.0f, -128};

struct Int8Layer {
  ActivationQuant output;
  std::vector<std::int8_t> weights;              // the PyTorch layout, values in [-127, 127]
  std::vector<float> weight_scales;              // per output channel
  std::vector<std::int32_t> bias;                // per output channel, scale s_in * s_w[c]
  std::vector<QuantizedMultiplier> multipliers;  // per output channel
};

struct Int8Model {
  std::array<Int8Layer, kLayerCount> layers;
  std::array<std::uint8_t, 256> sigmoid_table{};  // index q + 128 of deconv4's output -> pixel

  const ActivationQuant& input_of(std::size_t layer) const noexcept {
    return layer == 0 ? kInputQuant : layers[layer - 1].output;
  }
};

// Weight element (output channel c, index k within the channel's weights, in PyTorch order
// restricted to that channel) of layer l: where it sits in Int8Layer::weights. For conv and dense
// the channel's weights are one row; for a transposed conv they are W[:, c, :, :].
std::size_t weight_index(const LayerShape& layer, int channel, std::size_t k) noexcept;
std::size_t weights_per_channel(const LayerShape& layer) noexcept;

}  // namespace erm::int8
