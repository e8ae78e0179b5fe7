#include "algorithms/int8/model_blob.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "hal/base/crc32.hpp"
#include "hal/base/little_endian.hpp"

namespace erm::int8 {
namespace {

// The descriptor relies on the kind alone to say "transposed".
static_assert([] {
  for (const auto& l : kLayers)
    if (l.kind != LayerKind::dense && l.conv.transposed != (l.kind == LayerKind::deconv)) return false;
  return true;
}());

// ---- bytes -------------------------------------------------------------------------------

// Writes into a buffer sized in advance (kBlobBytes): no reallocation, no per-byte push_back.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_[at_++] = v; }
  void u32(std::uint32_t v) {
    base::store_le(v, out_.data() + at_);
    at_ += 4;
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  // int8 weights as their two's-complement bytes (C++20 defines the representation).
  void i8s(std::span<const std::int8_t> v) {
    if (!v.empty()) std::memcpy(out_.data() + at_, v.data(), v.size());
    at_ += v.size();
  }
  std::size_t size() const noexcept { return at_; }

 private:
  std::vector<std::uint8_t>& out_;
  std::size_t at_ = 0;
};

// Reads at a cursor. Callers check the size before reading, so a read past the end is a bug in
// this file: it yields zeros rather than touching memory outside the span.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::size_t at) : bytes_(bytes), at_(at) {}
  std::uint8_t u8() { return at_ < bytes_.size() ? bytes_[at_++] : 0; }
  std::uint32_t u32() {
    if (at_ > bytes_.size() || bytes_.size() - at_ < 4) {
      at_ = bytes_.size();
      return 0;
    }
    const std::uint32_t v = base::load_le<std::uint32_t>(bytes_.data() + at_);
    at_ += 4;
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  float f32() { return std::bit_cast<float>(u32()); }
  std::span<const std::uint8_t> take(std::size_t n) {
    if (at_ > bytes_.size() || n > bytes_.size() - at_) return {};
    const auto s = bytes_.subspan(at_, n);
    at_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_;
};

std::uint32_t read_u32_at(std::span<const std::uint8_t> bytes, std::size_t at) {
  return ByteReader(bytes, at).u32();
}

// ---- the architecture descriptor -----------------------------------------------------------

// One layer record's values, in file order; a dense layer is a 1x1 convolution on a 1x1 image.
struct LayerRecord {
  std::uint8_t kind = 0, relu = 0;
  std::array<std::uint32_t, 6> dims{};  // in_channels, out_channels, kernel, stride, in_size, out_size
};

constexpr std::array<std::string_view, 6> kConvDimNames{"in_channels", "out_channels", "kernel",
                                                        "stride", "in_size", "out_size"};
constexpr std::array<std::string_view, 6> kDenseDimNames{"in_features", "out_features", "kernel",
                                                         "stride", "in_size", "out_size"};

LayerRecord expected_record(const LayerShape& l) {
  LayerRecord r;
  r.kind = static_cast<std::uint8_t>(l.kind);
  r.relu = l.relu ? 1 : 0;
  if (l.kind == LayerKind::dense) {
    r.dims = {static_cast<std::uint32_t>(l.dense.in_features), static_cast<std::uint32_t>(l.dense.out_features), 1, 1, 1, 1};
  } else {
    const auto& c = l.conv;
    r.dims = {static_cast<std::uint32_t>(c.in_channels), static_cast<std::uint32_t>(c.out_channels),
              static_cast<std::uint32_t>(c.kernel), static_cast<std::uint32_t>(c.stride),
              static_cast<std::uint32_t>(c.in_size), static_cast<std::uint32_t>(c.out_size)};
  }
  return r;
}

std::string_view layer_name(const LayerShape& l) { return l.kind == LayerKind::dense ? l.dense.name : l.conv.name; }

std::string layer_label(std::size_t l) {
  return "layer " + std::to_string(l) + " (" + std::string(layer_name(kLayers[l])) + ")";
}

std::string fmt_float(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

std::string fmt_hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", static_cast<unsigned>(v));
  return buf;
}

std::string mismatch(std::string_view what, std::uint32_t got, std::uint32_t expected) {
  return "architecture mismatch: " + std::string(what) + " is " + std::to_string(got) + ", expected " +
         std::to_string(expected);
}

// Empty when the descriptor (which must be fully present) describes kLayers.
std::string check_descriptor(std::span<const std::uint8_t> bytes) {
  ByteReader r(bytes, kBlobDescriptorOffset);
  if (const auto n = r.u32(); n != kLayerCount) return mismatch("layer count", n, kLayerCount);
  if (const auto bits = r.u32(); bits != std::bit_cast<std::uint32_t>(kInputQuant.scale))
    return "architecture mismatch: input scale is " + fmt_float(std::bit_cast<float>(bits)) + ", expected " +
           fmt_float(kInputQuant.scale) + " (1/255)";
  if (const auto zp = r.i32(); zp != kInputQuant.zero_point)
    return "architecture mismatch: input zero point is " + std::to_string(zp) + ", expected " +
           std::to_string(kInputQuant.zero_point);
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const LayerRecord want = expected_record(kLayers[l]);
    const std::string label = layer_label(l) + " ";
    if (const auto kind = r.u8(); kind != want.kind) return mismatch(label + "kind", kind, want.kind);
    if (const auto relu = r.u8(); relu != want.relu) return mismatch(label + "relu", relu, want.relu);
    const auto& names = kLayers[l].kind == LayerKind::dense ? kDenseDimNames : kConvDimNames;
    for (std::size_t d = 0; d < want.dims.size(); ++d)
      if (const auto v = r.u32(); v != want.dims[d]) return mismatch(label + std::string(names[d]), v, want.dims[d]);
  }
  return {};
}

void write_descriptor(ByteWriter& w) {
  w.u32(static_cast<std::uint32_t>(kLayerCount));
  w.f32(kInputQuant.scale);
  w.i32(kInputQuant.zero_point);
  for (const auto& l : kLayers) {
    const LayerRecord r = expected_record(l);
    w.u8(r.kind);
    w.u8(r.relu);
    for (const auto d : r.dims) w.u32(d);
  }
}

// ---- values ----------------------------------------------------------------------------------

std::string shape_error(const Int8Model& model) {
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto& layer = model.layers[l];
    const auto channels = static_cast<std::size_t>(kLayers[l].out_channels());
    const auto wrong = [&](std::string_view what, std::size_t got, std::size_t want) {
      return layer_label(l) + ": " + std::to_string(got) + " " + std::string(what) + ", expected " + std::to_string(want);
    };
    if (layer.weights.size() != kLayers[l].weight_count()) return wrong("weights", layer.weights.size(), kLayers[l].weight_count());
    if (layer.weight_scales.size() != channels) return wrong("weight scales", layer.weight_scales.size(), channels);
    if (layer.bias.size() != channels) return wrong("biases", layer.bias.size(), channels);
    if (layer.multipliers.size() != channels) return wrong("multipliers", layer.multipliers.size(), channels);
  }
  return {};
}

bool positive_finite(float v) { return std::isfinite(v) && v > 0.0f; }

std::string check_channel(std::size_t l, std::size_t c, const Int8Layer& layer) {
  const auto where = [&] { return layer_label(l) + " channel " + std::to_string(c) + ": "; };
  if (const float s = layer.weight_scales[c]; !positive_finite(s))
    return where() + "weight scale " + fmt_float(s) + " is not finite and positive";
  const QuantizedMultiplier m = layer.multipliers[c];
  if (m.shift < kMinShift || m.shift > kMaxShift)
    return where() + "shift " + std::to_string(m.shift) + " outside [" + std::to_string(kMinShift) + ", " +
           std::to_string(kMaxShift) + "]";
  const bool zero = m.multiplier == 0 && m.shift == 0;
  if (!zero && m.multiplier < (std::int32_t{1} << 30))  // the upper bound 2^31 is int32's
    return where() + "multiplier " + std::to_string(m.multiplier) + " not in [2^30, 2^31) (nor 0 with shift 0)";
  // See the header: the accumulator, shifted left, must stay an int32.
  const std::int64_t bias = layer.bias[c];
  const std::int64_t worst = (bias < 0 ? -bias : bias) + max_abs_dot(kLayers[l]);
  const int left = m.shift > 0 ? m.shift : 0;
  if (worst > (((std::int64_t{1} << 31) - 1) >> left))
    return where() + "bias " + std::to_string(layer.bias[c]) + " with shift " + std::to_string(m.shift) +
           " can overflow the int32 accumulator ((|bias| + " + std::to_string(max_abs_dot(kLayers[l])) +
           ") * 2^" + std::to_string(left) + " >= 2^31)";
  return {};
}

// ---- parsing ---------------------------------------------------------------------------------

std::string truncated(std::size_t got) {
  return "truncated: " + std::to_string(got) + " bytes, expected " + std::to_string(kBlobBytes);
}

// Reads the parameters of a blob whose size, CRC and descriptor have been checked.
Int8Model decode(std::span<const std::uint8_t> bytes) {
  Int8Model model;
  ByteReader r(bytes, kBlobParamsOffset);
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    auto& layer = model.layers[l];
    const auto channels = static_cast<std::size_t>(kLayers[l].out_channels());
    layer.output.scale = r.f32();
    layer.output.zero_point = r.i32();
    layer.weight_scales.resize(channels);
    layer.bias.resize(channels);
    layer.multipliers.resize(channels);
    for (std::size_t c = 0; c < channels; ++c) {
      layer.weight_scales[c] = r.f32();
      layer.bias[c] = r.i32();
      layer.multipliers[c].multiplier = r.i32();
      layer.multipliers[c].shift = r.i32();
    }
    const auto w = r.take(kLayers[l].weight_count());
    layer.weights.resize(kLayers[l].weight_count());
    if (w.size() == layer.weights.size()) std::memcpy(layer.weights.data(), w.data(), w.size());  // bytes, not a struct
  }
  const auto table = r.take(model.sigmoid_table.size());
  for (std::size_t i = 0; i < table.size(); ++i) model.sigmoid_table[i] = table[i];
  return model;
}

}  // namespace

std::vector<std::uint8_t> serialize_model(const Int8Model& model) {
  if (!shape_error(model).empty()) return {};
  std::vector<std::uint8_t> out(kBlobBytes);
  ByteWriter w(out);
  for (const char c : kBlobMagic) w.u8(static_cast<std::uint8_t>(c));
  w.u32(kBlobVersion);
  write_descriptor(w);
  for (const auto& layer : model.layers) {
    w.f32(layer.output.scale);
    w.i32(layer.output.zero_point);
    for (std::size_t c = 0; c < layer.weight_scales.size(); ++c) {
      w.f32(layer.weight_scales[c]);
      w.i32(layer.bias[c]);
      w.i32(layer.multipliers[c].multiplier);
      w.i32(static_cast<std::int32_t>(layer.multipliers[c].shift));
    }
    w.i8s(layer.weights);
  }
  for (const std::uint8_t v : model.sigmoid_table) w.u8(v);
  w.u32(base::crc32_update(0, std::span(out).first(w.size())));
  return out;
}

std::string validate_model(const Int8Model& model) {
  if (auto why = shape_error(model); !why.empty()) return why;
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto& layer = model.layers[l];
    if (!positive_finite(layer.output.scale))
      return layer_label(l) + ": output scale " + fmt_float(layer.output.scale) + " is not finite and positive";
    if (const auto zp = layer.output.zero_point; zp < -128 || zp > 127)
      return layer_label(l) + ": output zero point " + std::to_string(zp) + " outside [-128, 127]";
    for (std::size_t c = 0; c < layer.weight_scales.size(); ++c)
      if (auto why = check_channel(l, c, layer); !why.empty()) return why;
    // memchr: the one pass over 4.3 M weights, at memory speed.
    if (const void* hit = std::memchr(layer.weights.data(), 0x80, layer.weights.size()); hit != nullptr)
      return layer_label(l) + ": weight " +
             std::to_string(static_cast<const std::int8_t*>(hit) - layer.weights.data()) +
             " is -128 (symmetric weights are in [-127, 127])";
  }
  for (std::size_t i = 1; i < model.sigmoid_table.size(); ++i)
    if (model.sigmoid_table[i] < model.sigmoid_table[i - 1])
      return "sigmoid table decreases at index " + std::to_string(i) + " (" + std::to_string(model.sigmoid_table[i - 1]) +
             " -> " + std::to_string(model.sigmoid_table[i]) + ")";
  return {};
}

base::Expected<Int8Model> parse_model(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kBlobHeaderBytes) return base::Expected<Int8Model>::failure(truncated(bytes.size()));
  for (std::size_t i = 0; i < sizeof kBlobMagic; ++i)
    if (bytes[i] != static_cast<std::uint8_t>(kBlobMagic[i])) return base::Expected<Int8Model>::failure("bad magic: not an ERMQ blob");
  if (const auto version = read_u32_at(bytes, 4); version != kBlobVersion)
    return base::Expected<Int8Model>::failure("unsupported format version " + std::to_string(version) + " (this loader reads " +
                                              std::to_string(kBlobVersion) + ")");
  if (bytes.size() == kBlobBytes) {
    const auto stored = read_u32_at(bytes, kBlobCrcOffset);
    const auto computed = base::crc32_update(0, bytes.first(kBlobCrcOffset));
    if (stored != computed) return base::Expected<Int8Model>::failure("bad CRC: stored " + fmt_hex(stored) + ", computed " + fmt_hex(computed));
  }
  if (bytes.size() < kBlobParamsOffset) return base::Expected<Int8Model>::failure(truncated(bytes.size()));
  if (auto why = check_descriptor(bytes); !why.empty()) return base::Expected<Int8Model>::failure(std::move(why));
  if (bytes.size() < kBlobBytes) return base::Expected<Int8Model>::failure(truncated(bytes.size()));
  if (bytes.size() > kBlobBytes)
    return base::Expected<Int8Model>::failure(std::to_string(bytes.size() - kBlobBytes) + " trailing bytes after the CRC (" +
                                              std::to_string(bytes.size()) + " bytes, expected " + std::to_string(kBlobBytes) + ")");
  Int8Model model = decode(bytes);
  if (auto why = validate_model(model); !why.empty()) return base::Expected<Int8Model>::failure(std::move(why));
  return model;
}

}  // namespace erm::int8
