#include "algorithms/int8/quantizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "algorithms/vae/vae_network.hpp"

namespace erm::int8 {
namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

// Copies the float network's buffers of one batch into HWC per image, as the int8 path stores
// them: conv/deconv outputs from CNHW, mu, fc1's hidden; deconv4 as its pre-sigmoid logit.
void collect(const vae::VaeNetwork<float>& net, vae::VaeNetwork<float>& mutable_net,
             std::array<std::vector<float>, kLayerCount>& out) {
  const int batch = net.batch();
  const vae::Workspace& w = net.plan();
  auto append_planes = [&](std::size_t layer, const float* cnhw, int channels, int pixels, bool logit) {
    auto& dst = out[layer];
    for (int b = 0; b < batch; ++b)
      for (int p = 0; p < pixels; ++p)
        for (int c = 0; c < channels; ++c) {
          float v = cnhw[(sz(c) * sz(batch) + sz(b)) * sz(pixels) + sz(p)];
          if (logit) {
            const float y = std::clamp(v, 1e-6f, 1.0f - 1e-6f);
            v = std::log(y / (1.0f - y));
          }
          dst.push_back(v);
        }
  };
  auto append_dense = [&](std::size_t layer, const float* features_by_batch, int features) {
    for (int b = 0; b < batch; ++b)
      for (int f = 0; f < features; ++f) out[layer].push_back(features_by_batch[sz(f) * sz(batch) + sz(b)]);
  };
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& l = vae::kEncoderConvs[i];
    append_planes(i, mutable_net.workspace(w.encoder_out[i]), l.out_channels, l.out_pixels(), false);
  }
  append_dense(kMuLayer, net.mu(), vae::kLatentSize);
  append_dense(kMuLayer + 1, mutable_net.workspace(w.hidden), vae::kFlatSize);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& l = vae::kDecoderDeconvs[i];
    append_planes(6 + i, mutable_net.workspace(w.decoder_out[i]), l.out_channels, l.out_pixels(), i == 3);
  }
}

CalibrationRange range_of(std::vector<float>& values, double percentile, bool relu) {
  CalibrationRange r;
  if (values.empty()) return {0.0, 1.0};
  if (percentile >= 1.0) {
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    r = {*lo, *hi};
  } else {
    const auto at = [&](double q) {
      auto nth = values.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
      std::nth_element(values.begin(), nth, values.end());
      return static_cast<double>(*nth);
    };
    r = {at(1.0 - percentile), at(percentile)};
  }
  if (relu) r.lo = 0.0;
  r.lo = std::min(r.lo, 0.0);
  r.hi = std::max(r.hi, r.lo + 1e-6);
  return r;
}

ActivationQuant activation_quant(CalibrationRange r, bool relu) {
  ActivationQuant q;
  q.scale = static_cast<float>((r.hi - r.lo) / 255.0);
  q.zero_point = relu ? -128 : static_cast<std::int32_t>(std::clamp(std::lround(-128.0 - r.lo / q.scale), -128L, 127L));
  return q;
}

}  // namespace

std::array<std::vector<float>, kLayerCount> float_layer_outputs(std::span<const float> params,
                                                                std::span<const unsigned char* const> frames) {
  std::array<std::vector<float>, kLayerCount> out;
  const int batch = static_cast<int>(frames.size());
  std::vector<float> memory(vae::Workspace::plan(batch).forward_end);
  vae::VaeNetwork<float> net(batch, memory);
  net.load_images(frames);
  net.forward(params.data(), false);
  collect(net, net, out);
  return out;
}

QuantizeResult quantize(std::span<const float> params, std::span<const unsigned char* const> frames,
                        const QuantizeOptions& options) {
  QuantizeResult result;
  std::array<std::vector<float>, kLayerCount> values;
  const auto batch = static_cast<std::size_t>(std::max(1, options.batch));
  for (std::size_t start = 0; start < frames.size(); start += batch) {
    const auto chunk = frames.subspan(start, std::min(batch, frames.size() - start));
    auto outputs = float_layer_outputs(params, chunk);
    for (std::size_t l = 0; l < kLayerCount; ++l) values[l].insert(values[l].end(), outputs[l].begin(), outputs[l].end());
  }

  Int8Model& model = result.model;
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const LayerShape& shape = kLayers[l];
    result.ranges[l] = range_of(values[l], options.percentile, shape.relu);
    if (l == kOutputLayer) {  // beyond +-12 the sigmoid is 0 or 255 in 8 bits anyway
      result.ranges[l].lo = std::max(result.ranges[l].lo, -12.0);
      result.ranges[l].hi = std::min(result.ranges[l].hi, 12.0);
    }
    Int8Layer& q = model.layers[l];
    q.output = activation_quant(result.ranges[l], shape.relu);
  }

  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const LayerShape& shape = kLayers[l];
    Int8Layer& q = model.layers[l];
    const std::string_view name = shape.kind == LayerKind::dense ? shape.dense.name : shape.conv.name;
    const float* w = params.data() + vae::weight_offset(name);
    const float* b = params.data() + vae::bias_offset(name);
    const double input_scale = model.input_of(l).scale;
    const std::size_t per_channel = weights_per_channel(shape);
    const int channels = shape.out_channels();
    q.weights.assign(shape.weight_count(), 0);
    q.weight_scales.assign(sz(channels), 1.0f);
    q.bias.assign(sz(channels), 0);
    q.multipliers.assign(sz(channels), {});
    for (int c = 0; c < channels; ++c) {
      double largest = 0.0;
      for (std::size_t k = 0; k < per_channel; ++k)
        largest = std::max(largest, std::abs(static_cast<double>(w[weight_index(shape, c, k)])));
      const double ws = largest > 0.0 ? largest / 127.0 : 1.0;
      q.weight_scales[sz(c)] = static_cast<float>(ws);
      for (std::size_t k = 0; k < per_channel; ++k) {
        const std::size_t at = weight_index(shape, c, k);
        q.weights[at] = static_cast<std::int8_t>(std::clamp(std::lround(w[at] / ws), -127L, 127L));
      }
      // The scales as stored (float) define the arithmetic, so the kernels and this agree.
      const double acc_scale = input_scale * static_cast<double>(q.weight_scales[sz(c)]);
      const double bias = std::round(static_cast<double>(b[c]) / acc_scale);
      q.bias[sz(c)] = static_cast<std::int32_t>(std::clamp(bias, -2147483648.0, 2147483647.0));
      q.multipliers[sz(c)] = quantize_multiplier(acc_scale / static_cast<double>(q.output.scale));
    }
  }

  const ActivationQuant& logits = model.layers[kOutputLayer].output;
  for (int u = 0; u < 256; ++u) {
    const double x = static_cast<double>(logits.scale) * static_cast<double>(u - 128 - logits.zero_point);
    model.sigmoid_table[sz(u)] = static_cast<std::uint8_t>(std::lround(255.0 / (1.0 + std::exp(-x))));
  }
  return result;
}

}  // namespace erm::int8
