#pragma once
// The deployable int8 model: the `.ermq` blob the firmware loads, its writer and its validating
// loader. The loader is the firmware's only gate between a file and the kernels, so it checks
// everything the kernels rely on and refuses anything else with a one-line reason; it never
// returns a partial model and never throws for bad data (it allocates the model's vectors).
//
// Layout, format version 1. Little-endian, no padding, every field written byte by byte. Every
// count is implied by the architecture (int8_model.hpp's kLayers): there are no length fields,
// and the size of a valid blob is the constant kBlobBytes (4,342,812 bytes).
//
//   header, 8 bytes
//     0   magic              4 bytes  "ERMQ"
//     4   version            u32      1
//   architecture descriptor, 272 bytes: must equal kLayers and kInputQuant field for field
//     8   layer_count        u32      10
//     12  input_scale        f32      1/255 (bit for bit: kInputQuant.scale)
//     16  input_zero_point   i32      -128
//     20  10 layer records, 26 bytes each:
//           +0   kind          u8   1 conv, 2 transposed conv, 3 dense
//           +1   relu          u8   0 or 1
//           +2   in_channels   u32  (dense: in_features)
//           +6   out_channels  u32  (dense: out_features)
//           +10  kernel        u32  (dense: 1)
//           +14  stride        u32  (dense: 1)
//           +18  in_size       u32  input side in pixels (dense: 1)
//           +22  out_size      u32  output side in pixels (dense: 1)
//   parameters, from byte 280, per layer in kLayers order (C output channels, W weights):
//     +0             output_scale       f32  finite, > 0
//     +4             output_zero_point  i32  in [-128, 127]
//     +8             C channel records, 16 bytes each:
//                      weight_scale f32 (finite, > 0), bias i32, multiplier i32, shift i32
//     +8 + 16 C      W weights, i8, in [-127, 127], PyTorch's layout (int8_model.hpp)
//   sigmoid table    256 bytes, u8, non-decreasing (index q + 128 of deconv4's output)
//   crc              u32  CRC-32 (hal/base/crc32.hpp) of every byte before it
//
// Requantisation parameters (requantize.hpp), per channel:
//   multiplier  in [2^30, 2^31), or 0 with shift 0 (a real multiplier of 0)
//   shift       in [-31, 30]: a right shift of more than 31 is undefined in
//               rounding_divide_by_pot (int32 >> 32); 30 is TFLite's limit on left shifts.
//   accumulator requantize.hpp shifts the int32 accumulator left by max(shift, 0) as a uint32,
//               so a large accumulator would wrap instead of saturating, and a large bias could
//               overflow the int32 sum itself (undefined). Both are excluded per channel:
//               (|bias| + max_abs_dot(layer)) * 2^max(shift, 0) < 2^31. For conv4, the widest
//               dot product, max_abs_dot is 66,584,576 (~2^26), so a left shift above 5 is
//               refused there whatever the bias; fc1 (32 taps) allows up to 11.
//
// The loader's order, which decides the reason given when several apply: size below the
// header (truncated), magic, version; then, if the size is exactly kBlobBytes, the CRC (so a
// damaged blob reads "bad CRC" whatever the damage hit); then the descriptor (a blob for another
// architecture reads "architecture mismatch", naming the layer and field, even though its size
// differs too); then the size (truncated, trailing bytes); then every value (validate_model).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/int8/int8_model.hpp"
#include "hal/base/expected.hpp"

namespace erm::int8 {

inline constexpr char kBlobMagic[4] = {'E', 'R', 'M', 'Q'};
inline constexpr std::uint32_t kBlobVersion = 1;

inline constexpr std::size_t kBlobHeaderBytes = 8;
inline constexpr std::size_t kBlobLayerRecordBytes = 26;
inline constexpr std::size_t kBlobDescriptorOffset = kBlobHeaderBytes;
inline constexpr std::size_t kBlobLayerRecordsOffset = kBlobDescriptorOffset + 12;
inline constexpr std::size_t kBlobParamsOffset = kBlobLayerRecordsOffset + kLayerCount * kBlobLayerRecordBytes;
inline constexpr std::size_t kBlobLayerHeadBytes = 8;       // output scale and zero point
inline constexpr std::size_t kBlobChannelRecordBytes = 16;  // weight scale, bias, multiplier, shift

inline constexpr int kMinShift = -31;
inline constexpr int kMaxShift = 30;

// Bytes of layer l's parameters: head, channel records, weights.
constexpr std::size_t blob_layer_bytes(const LayerShape& layer) {
  return kBlobLayerHeadBytes + kBlobChannelRecordBytes * static_cast<std::size_t>(layer.out_channels()) +
         layer.weight_count();
}
// Where layer l's parameters start.
constexpr std::size_t blob_layer_offset(std::size_t l) {
  std::size_t at = kBlobParamsOffset;
  for (std::size_t i = 0; i < l; ++i) at += blob_layer_bytes(kLayers[i]);
  return at;
}
constexpr std::size_t blob_channel_offset(std::size_t l, std::size_t channel) {
  return blob_layer_offset(l) + kBlobLayerHeadBytes + kBlobChannelRecordBytes * channel;
}
constexpr std::size_t blob_weights_offset(std::size_t l) {
  return blob_channel_offset(l, static_cast<std::size_t>(kLayers[l].out_channels()));
}
inline constexpr std::size_t kBlobSigmoidOffset = blob_layer_offset(kLayerCount);
inline constexpr std::size_t kBlobCrcOffset = kBlobSigmoidOffset + 256;
inline constexpr std::size_t kBlobBytes = kBlobCrcOffset + 4;

// Input values one output value of the layer sums over: conv in_channels x kernel^2, dense
// in_features, transposed conv in_channels x min(ceil(kernel / stride), in_size)^2 (the taps
// that land on one output pixel).
constexpr std::int64_t layer_taps(const LayerShape& layer) {
  if (layer.kind == LayerKind::dense) return layer.dense.in_features;
  const auto& c = layer.conv;
  if (!c.transposed) return static_cast<std::int64_t>(c.in_channels) * c.kernel * c.kernel;
  int per_side = (c.kernel + c.stride - 1) / c.stride;
  per_side = per_side < c.in_size ? per_side : c.in_size;
  return static_cast<std::int64_t>(c.in_channels) * per_side * per_side;
}
// The largest |sum of w * (q - zp)| the layer can form: |w| <= 127 and |q - zp| <= 255. The bound
// uses 256 so that it also holds for every partial sum when a kernel folds the zero point into
// the bias (sum w*q and zp * sum w, each at most 128 * 127 per tap).
constexpr std::int64_t max_abs_dot(const LayerShape& layer) { return layer_taps(layer) * 127 * 256; }

static_assert(kBlobParamsOffset == 280);
static_assert(kBlobBytes == 4'342'812);

// The blob of `model`, kBlobBytes long. It writes values as they are (so tools and tests can
// make blobs the loader refuses; check validate_model first); it returns an empty vector when a
// vector's size does not match the architecture, since there is nothing sensible to write then.
std::vector<std::uint8_t> serialize_model(const Int8Model& model);

// Parses and checks a whole blob (the order of the checks is at the top of this file): the model
// or the one-line reason there is none, never a partial model.
base::Expected<Int8Model> parse_model(std::span<const std::uint8_t> bytes);

// Empty when the firmware would accept `model`; else the loader's reason, naming the layer
// and channel or weight: vector sizes, scales, zero points, multipliers, shifts, the
// accumulator bound, weights of -128, a decreasing sigmoid table.
std::string validate_model(const Int8Model& model);

}  // namespace erm::int8
