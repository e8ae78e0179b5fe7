#pragma once
// The World Models VAE (METHOD.md section 3; the PyTorch port ctallec/world-models,
// models/vae.py), as compile-time data: layer geometry, parameter tensors with the port's names,
// shapes and order, and the sizes every buffer is derived from. Float training, float
// inference and (later) int8 inference all read this one description.

#include <array>
#include <cstddef>
#include <string_view>

namespace erm::vae {

inline constexpr int kImageSize = 64;                                          // pixels per side
inline constexpr int kImageChannels = 3;                                       // RGB
inline constexpr int kLatentSize = 32;                                         // z
inline constexpr int kFlatSize = 1024;                                         // encoder output 256 x 2 x 2, decoder input 1024 x 1 x 1
inline constexpr int kImageValues = kImageChannels * kImageSize * kImageSize;  // 12,288

// One (transposed) convolution, square kernels, no padding. For a convolution `in_size` is the
// image it reads and `out_size` the grid it produces; a transposed convolution does the reverse.
// Either way the lowering works on the pair (image side, grid side) = (large, small).
struct ConvLayer {
  std::string_view name;  // "encoder.conv1" ...
  int in_channels, out_channels, kernel, stride, in_size, out_size;
  bool transposed;

  constexpr int image_size() const { return transposed ? out_size : in_size; }
  constexpr int image_channels() const { return transposed ? out_channels : in_channels; }
  constexpr int grid_size() const { return transposed ? in_size : out_size; }
  constexpr int grid_channels() const { return transposed ? in_channels : out_channels; }
  // Rows of the lowered (im2col) matrix: image channels x kernel x kernel.
  constexpr int patch_size() const { return image_channels() * kernel * kernel; }
  constexpr int grid_pixels() const { return grid_size() * grid_size(); }
  constexpr int in_pixels() const { return in_size * in_size; }
  constexpr int out_pixels() const { return out_size * out_size; }
  constexpr std::size_t weight_count() const {
    return static_cast<std::size_t>(in_channels) * static_cast<std::size_t>(out_channels * kernel * kernel);
  }
  constexpr std::size_t macs() const {
    return weight_count() * static_cast<std::size_t>(transposed ? in_pixels() : out_pixels());
  }
  // PyTorch's output sizes: a convolution floors (31 -> 14 leaves the last row unread), a
  // transposed convolution covers (grid - 1) * stride + kernel exactly.
  constexpr bool consistent() const {
    return transposed ? (grid_size() - 1) * stride + kernel == image_size()
                      : (image_size() - kernel) / stride + 1 == grid_size();
  }
};

struct DenseLayer {
  std::string_view name;
  int in_features, out_features;
  constexpr std::size_t weight_count() const {
    return static_cast<std::size_t>(in_features) * static_cast<std::size_t>(out_features);
  }
};

inline constexpr std::array<ConvLayer, 4> kEncoderConvs{{
    {"encoder.conv1", 3, 32, 4, 2, 64, 31, false},
    {"encoder.conv2", 32, 64, 4, 2, 31, 14, false},
    {"encoder.conv3", 64, 128, 4, 2, 14, 6, false},
    {"encoder.conv4", 128, 256, 4, 2, 6, 2, false},
}};
inline constexpr DenseLayer kFcMu{"encoder.fc_mu", kFlatSize, kLatentSize};
inline constexpr DenseLayer kFcLogSigma{"encoder.fc_logsigma", kFlatSize, kLatentSize};
inline constexpr DenseLayer kFc1{"decoder.fc1", kLatentSize, kFlatSize};
inline constexpr std::array<ConvLayer, 4> kDecoderDeconvs{{
    {"decoder.deconv1", 1024, 128, 5, 2, 1, 5, true},
    {"decoder.deconv2", 128, 64, 5, 2, 5, 13, true},
    {"decoder.deconv3", 64, 32, 6, 2, 13, 30, true},
    {"decoder.deconv4", 32, 3, 6, 2, 30, 64, true},
}};

// The parameter tensors in the port's state_dict order, which is also their order in the
// contiguous parameter block. Shapes as PyTorch stores them: Conv2d [out, in, kH, kW],
// ConvTranspose2d [in, out, kH, kW], Linear [out, in].
struct TensorInfo {
  std::string_view layer;  // "encoder.conv1"
  bool is_bias;
  std::array<int, 4> shape;  // unused trailing dimensions are 0
  int rank;
  std::size_t offset;  // into the parameter block, in values
  std::size_t count;
};

namespace detail {
constexpr TensorInfo conv_weight(const ConvLayer& l, std::size_t offset) {
  const int first = l.transposed ? l.in_channels : l.out_channels;
  const int second = l.transposed ? l.out_channels : l.in_channels;
  return {l.name, false, {first, second, l.kernel, l.kernel}, 4, offset, l.weight_count()};
}
constexpr TensorInfo conv_bias(const ConvLayer& l, std::size_t offset) {
  return {l.name, true, {l.out_channels, 0, 0, 0}, 1, offset, static_cast<std::size_t>(l.out_channels)};
}
constexpr TensorInfo dense_weight(const DenseLayer& l, std::size_t offset) {
  return {l.name, false, {l.out_features, l.in_features, 0, 0}, 2, offset, l.weight_count()};
}
constexpr TensorInfo dense_bias(const DenseLayer& l, std::size_t offset) {
  return {l.name, true, {l.out_features, 0, 0, 0}, 1, offset, static_cast<std::size_t>(l.out_features)};
}

constexpr std::array<TensorInfo, 22> make_tensor_table() {
  std::array<TensorInfo, 22> t{};
  std::size_t at = 0, n = 0;
  auto push = [&](TensorInfo info) {
    t[n++] = info;
    at += info.count;
  };
  for (const auto& l : kEncoderConvs) {
    push(conv_weight(l, at));
    push(conv_bias(l, at));
  }
  for (const auto* l : {&kFcMu, &kFcLogSigma, &kFc1}) {
    push(dense_weight(*l, at));
    push(dense_bias(*l, at));
  }
  for (const auto& l : kDecoderDeconvs) {
    push(conv_weight(l, at));
    push(conv_bias(l, at));
  }
  return t;
}
}  // namespace detail

inline constexpr std::array<TensorInfo, 22> kTensors = detail::make_tensor_table();
inline constexpr std::size_t kParameterCount = kTensors.back().offset + kTensors.back().count;

// Where a layer's weight and bias start in the parameter block.
constexpr std::size_t weight_offset(std::string_view layer) {
  for (const auto& t : kTensors)
    if (t.layer == layer && !t.is_bias) return t.offset;
  return kParameterCount;
}
constexpr std::size_t bias_offset(std::string_view layer) {
  for (const auto& t : kTensors)
    if (t.layer == layer && t.is_bias) return t.offset;
  return kParameterCount;
}

constexpr std::size_t total_macs() {
  std::size_t macs = kFcMu.weight_count() + kFcLogSigma.weight_count() + kFc1.weight_count();
  for (const auto& l : kEncoderConvs) macs += l.macs();
  for (const auto& l : kDecoderDeconvs) macs += l.macs();
  return macs;
}

// METHOD.md section 3's figures, so a change of architecture cannot go unnoticed.
static_assert(kParameterCount == 4'348'547);
static_assert(total_macs() > 38'700'000 && total_macs() < 38'900'000);
static_assert([] {
  for (const auto& l : kEncoderConvs)
    if (!l.consistent()) return false;
  for (const auto& l : kDecoderDeconvs)
    if (!l.consistent()) return false;
  return kEncoderConvs.back().out_channels * kEncoderConvs.back().out_pixels() == kFlatSize &&
         kDecoderDeconvs.front().in_channels == kFlatSize;
}());

}  // namespace erm::vae
