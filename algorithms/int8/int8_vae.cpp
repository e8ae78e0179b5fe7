#include "algorithms/int8/int8_vae.hpp"

#include <cstring>

#include "algorithms/detection/reconstruction_error.hpp"
#include "algorithms/int8/epilogue.hpp"

namespace erm::int8 {
namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

// The plain [cols][depth] weight matrix each layer's GEMM multiplies, from the PyTorch layout:
//   conv    cols = out channels,               depth = (kh, kw, in) -- a HWC patch
//   dense   cols = outputs, depth = inputs; fc_mu's inputs reordered from (c, y, x) to (y, x, c)
//   deconv  cols = (kh, kw, out) taps,         depth = in channels
std::vector<std::int8_t> gemm_matrix(const LayerShape& l, const std::vector<std::int8_t>& w) {
  std::vector<std::int8_t> m(w.size());
  if (l.kind == LayerKind::conv) {
    const int k = l.conv.kernel, in = l.conv.in_channels;
    for (int o = 0; o < l.conv.out_channels; ++o)
      for (int i = 0; i < in; ++i)
        for (int ky = 0; ky < k; ++ky)
          for (int kx = 0; kx < k; ++kx)
            m[sz(o) * sz(l.conv.patch_size()) + sz((ky * k + kx) * in + i)] = w[sz(((o * in + i) * k + ky) * k + kx)];
  } else if (l.kind == LayerKind::deconv) {
    const int k = l.conv.kernel, in = l.conv.in_channels, out = l.conv.out_channels;
    for (int i = 0; i < in; ++i)
      for (int o = 0; o < out; ++o)
        for (int ky = 0; ky < k; ++ky)
          for (int kx = 0; kx < k; ++kx)
            m[sz((ky * k + kx) * out + o) * sz(in) + sz(i)] = w[sz(((i * out + o) * k + ky) * k + kx)];
  } else if (l.dense.name == vae::kFcMu.name) {
    const int channels = vae::kEncoderConvs.back().out_channels, pixels = vae::kEncoderConvs.back().out_pixels();
    for (int o = 0; o < l.dense.out_features; ++o)
      for (int c = 0; c < channels; ++c)
        for (int p = 0; p < pixels; ++p)
          m[sz(o * l.dense.in_features + p * channels + c)] = w[sz(o * l.dense.in_features + c * pixels + p)];
  } else {
    m = w;
  }
  return m;
}

}  // namespace

Int8Vae::Int8Vae(const Int8Model& model, KernelIsa isa) : model_(model), kernel_(&gemm_kernel(isa)) {
  activation_offset_[0] = 0;
  std::size_t at = vae::kImageValues;
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    activation_offset_[l + 1] = at;
    at += kLayers[l].output_count();
  }
  for (std::size_t l = 0; l < kLayerCount; ++l) prepare(l);
  // What the ticks read is now packed: the vectors are cut to size (grown layer by layer they
  // held 8 MB for 4.3 MB; shrink_to_fit does nothing without exceptions) and the layers' own
  // weights released (another 4.3 MB). The firmware's heap: erm-ecu --check --json.
  std::vector<std::int8_t>(weights_.begin(), weights_.end()).swap(weights_);
  std::vector<std::int32_t>(biases_.begin(), biases_.end()).swap(biases_);
  for (Int8Layer& layer : model_.layers) std::vector<std::int8_t>().swap(layer.weights);
}

void Int8Vae::prepare(std::size_t layer) {
  const LayerShape& l = kLayers[layer];
  const Int8Layer& q = model_.layers[layer];
  Prepared& p = prepared_[layer];
  const std::vector<std::int8_t> m = gemm_matrix(l, q.weights);
  p.gemm_depth = l.kind == LayerKind::conv     ? l.conv.patch_size()
                 : l.kind == LayerKind::deconv ? l.conv.in_channels
                                               : l.dense.in_features;
  p.gemm_cols = static_cast<int>(m.size() / sz(p.gemm_depth));
  p.weights = weights_.size();
  weights_.resize(weights_.size() + kernel_->packed_size(p.gemm_cols, p.gemm_depth));
  kernel_->pack(m.data(), p.gemm_cols, p.gemm_depth, weights_.data() + p.weights);

  // sum_k w (x - zp) = sum_k w u - (zp + 128) sum_k w, with u = x + 128 the stored operand.
  const std::int32_t input_offset = model_.input_of(layer).zero_point + 128;
  std::vector<std::int32_t> column_sums(sz(p.gemm_cols), 0);
  for (std::size_t c = 0; c < column_sums.size(); ++c)
    for (std::size_t k = 0; k < sz(p.gemm_depth); ++k) column_sums[c] += m[c * sz(p.gemm_depth) + k];
  p.bias = biases_.size();
  if (l.kind == LayerKind::deconv) {
    biases_.insert(biases_.end(), q.bias.begin(), q.bias.end());
    p.tap_correction = biases_.size();
    for (const std::int32_t s : column_sums) biases_.push_back(-input_offset * s);
    p.has_tap_correction = input_offset != 0;  // inputs after a ReLU have zero point -128: none
  } else {
    for (std::size_t c = 0; c < column_sums.size(); ++c) biases_.push_back(q.bias[c] - input_offset * column_sums[c]);
  }
  // The multipliers as arrays for the vectorised requantisation (epilogue.hpp).
  p.multiplier = biases_.size();
  for (const auto& qm : q.multipliers) biases_.push_back(qm.multiplier);
  p.left_shift = biases_.size();
  for (const auto& qm : q.multipliers) biases_.push_back(qm.shift > 0 ? qm.shift : 0);
  p.right_shift = biases_.size();
  for (const auto& qm : q.multipliers) biases_.push_back(qm.shift > 0 ? 0 : -qm.shift);
  p.output_zero_point = q.output.zero_point;
  p.lo = l.relu ? q.output.zero_point : -128;
}

void Int8Vae::requantize_row(std::size_t layer, std::size_t channel_count, const std::int32_t* acc,
                             std::uint8_t* out) noexcept {
  const Prepared& p = prepared_[layer];
  const ChannelRequant q{biases_.data() + p.bias, biases_.data() + p.multiplier, biases_.data() + p.left_shift,
                         biases_.data() + p.right_shift};
  requantize_channels(acc, q, p.output_zero_point, p.lo, channel_count, out);
}

void Int8Vae::run_conv(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept {
  const vae::ConvLayer& g = kLayers[layer].conv;
  const Prepared& p = prepared_[layer];
  const std::size_t row_bytes = sz(g.kernel * g.in_channels), patch = sz(g.patch_size());
  // im2col in HWC: each kernel row of a patch is one contiguous run of kernel * in_channels bytes.
  std::uint8_t* col = patches_.data();
  for (int oy = 0; oy < g.out_size; ++oy)
    for (int ox = 0; ox < g.out_size; ++ox)
      for (int ky = 0; ky < g.kernel; ++ky) {
        const std::uint8_t* src = in + (sz(g.stride * oy + ky) * sz(g.in_size) + sz(g.stride * ox)) * sz(g.in_channels);
        std::memcpy(col, src, row_bytes);
        col += row_bytes;
      }
  kernel_->gemm(patches_.data(), patch, weights_.data() + p.weights, g.out_pixels(), p.gemm_cols, p.gemm_depth,
                products_.data(), sz(p.gemm_cols));
  for (std::size_t px = 0; px < sz(g.out_pixels()); ++px)
    requantize_row(layer, sz(g.out_channels), products_.data() + px * sz(p.gemm_cols), out + px * sz(g.out_channels));
}

void Int8Vae::run_dense(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept {
  const Prepared& p = prepared_[layer];
  kernel_->gemm(in, sz(p.gemm_depth), weights_.data() + p.weights, 1, p.gemm_cols, p.gemm_depth, products_.data(),
                sz(p.gemm_cols));
  requantize_row(layer, sz(p.gemm_cols), products_.data(), out);
}

void Int8Vae::run_deconv(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept {
  const vae::ConvLayer& g = kLayers[layer].conv;
  const Prepared& p = prepared_[layer];
  const std::size_t channels = sz(g.out_channels), taps = sz(p.gemm_cols);
  std::memset(accumulators_.data(), 0, sizeof(std::int32_t) * kLayers[layer].output_count());
  for (int iy = 0; iy < g.in_size; ++iy) {
    // One input row: D[ix][(ky, kx, o)] for every pixel of the row and every tap.
    kernel_->gemm(in + sz(iy * g.in_size) * sz(g.in_channels), sz(g.in_channels), weights_.data() + p.weights,
                  g.in_size, p.gemm_cols, p.gemm_depth, products_.data(), taps);
    if (p.has_tap_correction)
      for (int ix = 0; ix < g.in_size; ++ix) {
        std::int32_t* d = products_.data() + sz(ix) * taps;
        const std::int32_t* correction = biases_.data() + p.tap_correction;
        for (std::size_t t = 0; t < taps; ++t) d[t] += correction[t];
      }
    scatter_taps(products_.data(), g.in_size, g.kernel, g.stride, g.out_size, channels,
                 accumulators_.data() + sz(g.stride * iy) * sz(g.out_size) * channels);
  }
  for (std::size_t px = 0; px < sz(g.out_pixels()); ++px)
    requantize_row(layer, channels, accumulators_.data() + px * channels, out + px * channels);
}

base::Result<double> Int8Vae::reconstruction_error(const hal::Image& frame) noexcept {
  // The input scheme (scale 1/255, zero point -128) makes the stored operand the pixel itself.
  std::memcpy(activations_.data(), frame.pixels.data(), vae::kImageValues);
  // Layer l reads layer l - 1's output: conv4 -> fc_mu -> fc1 (the decoder reads mu) -> deconv1.
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const std::uint8_t* in = activations_.data() + activation_offset_[l];
    std::uint8_t* out = activations_.data() + activation_offset_[l + 1];
    switch (kLayers[l].kind) {
      case LayerKind::conv: run_conv(l, in, out); break;
      case LayerKind::dense: run_dense(l, in, out); break;
      case LayerKind::deconv: run_deconv(l, in, out); break;
    }
  }
  const std::uint8_t* logits = activations_.data() + activation_offset_[kOutputLayer + 1];
  for (std::size_t k = 0; k < vae::kImageValues; ++k) reconstruction_[k] = model_.sigmoid_table[logits[k]];
  return detection::reconstruction_error(frame.pixels, reconstruction_);
}

std::array<float, vae::kLatentSize> Int8Vae::mu() const noexcept {
  std::array<float, vae::kLatentSize> out{};
  const ActivationQuant& q = model_.layers[kMuLayer].output;
  const std::uint8_t* stored = activations_.data() + activation_offset_[kMuLayer + 1];
  for (std::size_t j = 0; j < out.size(); ++j)
    out[j] = q.scale * static_cast<float>(static_cast<std::int32_t>(stored[j]) - 128 - q.zero_point);
  return out;
}

std::span<const std::uint8_t> Int8Vae::layer_output(std::size_t layer) const noexcept {
  return {activations_.data() + activation_offset_[layer + 1], kLayers[layer].output_count()};
}

}  // namespace erm::int8
