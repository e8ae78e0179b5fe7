#include <catch2/catch.hpp>

#include <bit>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "algorithms/int8/model_blob.hpp"
#include "hal/base/crc32.hpp"
#include "tests/fuzz/random_int8_model.hpp"

using namespace erm::int8;
using Blob = std::vector<std::uint8_t>;

namespace {

const Int8Model& base_model() {
  static const Int8Model m = testing::random_valid_model(20240611);
  return m;
}
const Blob& base_blob() {
  static const Blob b = serialize_model(base_model());
  return b;
}

std::string parse_error(const Blob& blob) {
  const auto r = parse_model(blob);
  return r.ok() ? std::string("accepted") : r.error();
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

void put_u32(Blob& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_i32(Blob& b, std::size_t at, std::int32_t v) { put_u32(b, at, static_cast<std::uint32_t>(v)); }
void put_f32(Blob& b, std::size_t at, float v) { put_u32(b, at, std::bit_cast<std::uint32_t>(v)); }
// What a tool that edits a blob on purpose does: the CRC no longer stands in the way.
void reseal(Blob& b) { put_u32(b, kBlobCrcOffset, erm::base::crc32_update(0, std::span(b).first(kBlobCrcOffset))); }

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

bool same_model(const Int8Model& a, const Int8Model& b) {
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const auto &x = a.layers[l], &y = b.layers[l];
    if (!same_bits(x.output.scale, y.output.scale) || x.output.zero_point != y.output.zero_point) return false;
    if (x.weights != y.weights || x.bias != y.bias || x.weight_scales.size() != y.weight_scales.size()) return false;
    for (std::size_t c = 0; c < x.weight_scales.size(); ++c)
      if (!same_bits(x.weight_scales[c], y.weight_scales[c]) || x.multipliers[c].multiplier != y.multipliers[c].multiplier ||
          x.multipliers[c].shift != y.multipliers[c].shift)
        return false;
  }
  return a.sigmoid_table == b.sigmoid_table;
}

// Offsets of the fields of channel c's record and of weight i of layer l.
std::size_t scale_at(std::size_t l, std::size_t c) { return blob_channel_offset(l, c); }
std::size_t bias_at(std::size_t l, std::size_t c) { return blob_channel_offset(l, c) + 4; }
std::size_t multiplier_at(std::size_t l, std::size_t c) { return blob_channel_offset(l, c) + 8; }
std::size_t shift_at(std::size_t l, std::size_t c) { return blob_channel_offset(l, c) + 12; }
std::size_t layer_record_at(std::size_t l) { return kBlobLayerRecordsOffset + l * kBlobLayerRecordBytes; }

// Positions for the bit-flip tests: every region of the blob and every kind of field, edges
// included (each check reads the whole 4.3 MB blob, so not every byte).
std::vector<std::size_t> flip_positions() {
  std::vector<std::size_t> at;
  for (std::size_t i = kBlobHeaderBytes; i < kBlobParamsOffset; i += 13) at.push_back(i);
  at.push_back(kBlobParamsOffset - 1);
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    const std::size_t head = blob_layer_offset(l), weights = blob_weights_offset(l);
    const std::size_t end = l + 1 < kLayerCount ? blob_layer_offset(l + 1) : kBlobSigmoidOffset;
    // Output scale (mantissa, exponent), zero point (low, high byte).
    for (const std::size_t i : {0, 3, 4, 7}) at.push_back(head + i);
    // The last channel record: weight scale, bias (high byte), multiplier (high byte), shift.
    for (const std::size_t i : {1, 7, 11, 12}) at.push_back(weights - 16 + i);
    at.push_back(weights);
    at.push_back(weights + (end - weights) / 2);
    at.push_back(end - 1);
  }
  for (std::size_t i = 0; i < 256; i += 61) at.push_back(kBlobSigmoidOffset + i);
  at.push_back(kBlobCrcOffset - 1);
  for (std::size_t i = 0; i < 4; ++i) at.push_back(kBlobCrcOffset + i);
  return at;
}

}  // namespace

TEST_CASE("model blob: layout constants follow the architecture") {
  REQUIRE(kBlobParamsOffset == 280);
  std::size_t weights = 0, channels = 0;
  for (const auto& l : kLayers) {
    weights += l.weight_count();
    channels += static_cast<std::size_t>(l.out_channels());
  }
  REQUIRE(weights == 4'313'984);  // every VAE parameter but fc_logsigma and the biases
  REQUIRE(channels == 1763);
  REQUIRE(kBlobBytes == 280 + kLayerCount * 8 + 16 * channels + weights + 256 + 4);
  REQUIRE(blob_weights_offset(9) + kLayers[9].weight_count() == kBlobSigmoidOffset);
  // The widest dot product is conv4's: 128 x 4 x 4 taps; deconv1 reads a 1x1 input.
  REQUIRE(layer_taps(kLayers[3]) == 2048);
  REQUIRE(layer_taps(kLayers[6]) == 1024);
  REQUIRE(layer_taps(kLayers[7]) == 128 * 9);
  REQUIRE(max_abs_dot(kLayers[3]) == 66'584'576);
}

TEST_CASE("model blob: a valid model round-trips exactly") {
  const Blob& blob = base_blob();
  REQUIRE(validate_model(base_model()).empty());
  REQUIRE(blob.size() == kBlobBytes);
  REQUIRE(std::memcmp(blob.data(), "ERMQ", 4) == 0);
  const auto r = parse_model(blob);
  INFO(r.error());
  REQUIRE(r.ok());
  REQUIRE(r.error().empty());
  REQUIRE(same_model(r.value(), base_model()));
  REQUIRE(serialize_model(r.value()) == blob);
  // Another seed: another blob, also exact.
  const Int8Model other = testing::random_valid_model(7);
  const Blob other_blob = serialize_model(other);
  REQUIRE(other_blob != blob);
  auto r2 = parse_model(other_blob);
  REQUIRE(r2.ok());
  const Int8Model taken = std::move(r2).take();
  REQUIRE(same_model(taken, other));
}

TEST_CASE("model blob: the writer refuses a model whose vectors do not fit the architecture") {
  Int8Model m = base_model();
  m.layers[5].bias.pop_back();
  REQUIRE(serialize_model(m).empty());
  REQUIRE(validate_model(m) == "layer 5 (decoder.fc1): 1023 biases, expected 1024");
  m = base_model();
  m.layers[0].weights.push_back(0);
  REQUIRE(serialize_model(m).empty());
  REQUIRE(starts_with(validate_model(m), "layer 0 (encoder.conv1): 1537 weights, expected 1536"));
}

TEST_CASE("model blob: every truncation is refused as truncated, naming both sizes") {
  const Blob& blob = base_blob();
  std::vector<std::size_t> cuts;
  for (std::size_t n = 0; n < 512; ++n) cuts.push_back(n);
  for (std::size_t n = 512; n < kBlobBytes - 64; n += 10'007) cuts.push_back(n);
  for (std::size_t n = kBlobBytes - 64; n < kBlobBytes; ++n) cuts.push_back(n);
  for (const std::size_t n : cuts) {
    const auto r = parse_model(std::span(blob).first(n));
    INFO("cut at " << n << ": " << r.error());
    REQUIRE(!r.ok());
    REQUIRE(r.error() == "truncated: " + std::to_string(n) + " bytes, expected " + std::to_string(kBlobBytes));
  }
}

TEST_CASE("model blob: trailing bytes are refused") {
  Blob blob = base_blob();
  blob.push_back(0);
  REQUIRE(parse_error(blob) == "1 trailing bytes after the CRC (4342813 bytes, expected 4342812)");
  blob.resize(kBlobBytes + 4096, 0xAB);
  REQUIRE(starts_with(parse_error(blob), "4096 trailing bytes after the CRC"));
}

TEST_CASE("model blob: magic and version are checked before anything else") {
  Blob blob = base_blob();
  for (std::size_t i = 0; i < 4; ++i) {
    blob[i] ^= 0x20;
    REQUIRE(parse_error(blob) == "bad magic: not an ERMQ blob");
    blob[i] ^= 0x20;
  }
  for (std::size_t bit = 0; bit < 32; ++bit) {
    blob[4 + bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    REQUIRE(parse_error(blob) == "unsupported format version " + std::to_string(1U ^ (1U << bit)) + " (this loader reads 1)");
    blob[4 + bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
  }
  REQUIRE(parse_error(blob) == "accepted");
}

TEST_CASE("model blob: a single bit flip anywhere after the header is a bad CRC") {
  Blob blob = base_blob();
  const auto positions = flip_positions();
  REQUIRE(positions.size() > 120);
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const std::size_t at = positions[k];
    const auto bit = static_cast<std::uint8_t>(1U << (k % 8));
    blob[at] ^= bit;
    const std::string why = parse_error(blob);
    INFO("flip at byte " << at << ": " << why);
    REQUIRE(starts_with(why, "bad CRC: stored 0x"));
    blob[at] ^= bit;
  }
  REQUIRE(blob == base_blob());
}

TEST_CASE("model blob: with the CRC recomputed, a flip is refused by meaning or read back exactly") {
  Blob blob = base_blob();
  const auto positions = flip_positions();
  std::size_t refused = 0, accepted = 0;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const std::size_t at = positions[k];
    if (at >= kBlobCrcOffset) continue;
    const auto bit = static_cast<std::uint8_t>(1U << (k % 8));
    blob[at] ^= bit;
    reseal(blob);
    const auto r = parse_model(blob);
    INFO("flip at byte " << at << ": " << r.error());
    REQUIRE(!starts_with(r.error(), "bad CRC"));
    if (at < kBlobParamsOffset) REQUIRE(starts_with(r.error(), "architecture mismatch: "));
    if (r.ok()) {
      ++accepted;  // a value still in range (a weight, a scale's mantissa, a bias...)
      REQUIRE(serialize_model(r.value()) == blob);
    } else {
      ++refused;
    }
    blob[at] ^= bit;
  }
  reseal(blob);
  REQUIRE(blob == base_blob());
  REQUIRE(refused > 30);
  REQUIRE(accepted > 20);
}

TEST_CASE("model blob: architecture mismatches name the layer and the field") {
  const Blob& base = base_blob();
  struct Case {
    std::size_t at;
    std::uint32_t value;
    int bytes;
    std::string why;
  };
  const std::vector<Case> cases{
      {kBlobDescriptorOffset, 9, 4, "architecture mismatch: layer count is 9, expected 10"},
      {kBlobDescriptorOffset + 8, static_cast<std::uint32_t>(-127), 4, "architecture mismatch: input zero point is -127, expected -128"},
      {layer_record_at(0), 2, 1, "architecture mismatch: layer 0 (encoder.conv1) kind is 2, expected 1"},
      {layer_record_at(4) + 1, 1, 1, "architecture mismatch: layer 4 (encoder.fc_mu) relu is 1, expected 0"},
      {layer_record_at(9) + 1, 1, 1, "architecture mismatch: layer 9 (decoder.deconv4) relu is 1, expected 0"},
      {layer_record_at(3) + 6, 255, 4, "architecture mismatch: layer 3 (encoder.conv4) out_channels is 255, expected 256"},
      {layer_record_at(5) + 2, 64, 4, "architecture mismatch: layer 5 (decoder.fc1) in_features is 64, expected 32"},
      {layer_record_at(5) + 10, 0, 4, "architecture mismatch: layer 5 (decoder.fc1) kernel is 0, expected 1"},
      {layer_record_at(2) + 14, 3, 4, "architecture mismatch: layer 2 (encoder.conv3) stride is 3, expected 2"},
      {layer_record_at(8) + 18, 14, 4, "architecture mismatch: layer 8 (decoder.deconv3) in_size is 14, expected 13"},
      {layer_record_at(9) + 22, 65, 4, "architecture mismatch: layer 9 (decoder.deconv4) out_size is 65, expected 64"},
  };
  for (const auto& c : cases) {
    Blob blob = base;
    if (c.bytes == 1)
      blob[c.at] = static_cast<std::uint8_t>(c.value);
    else
      put_u32(blob, c.at, c.value);
    reseal(blob);
    REQUIRE(parse_error(blob) == c.why);
    // A blob written for that other architecture has another size too: still named as such.
    blob.resize(kBlobBytes + 1000);
    REQUIRE(parse_error(blob) == c.why);
    blob.resize(kBlobBytes - 1000);
    REQUIRE(parse_error(blob) == c.why);
  }
  Blob blob = base;
  put_f32(blob, kBlobDescriptorOffset + 4, 1.0f / 256.0f);
  reseal(blob);
  REQUIRE(parse_error(blob) == "architecture mismatch: input scale is 0.00390625, expected 0.00392156886 (1/255)");
}

TEST_CASE("model blob: out-of-range values are refused with the reason (CRC recomputed)") {
  const Blob& base = base_blob();
  const auto refuse = [&](auto edit) {
    Blob blob = base;
    edit(blob);
    reseal(blob);
    return parse_error(blob);
  };
  SECTION("zero points") {
    REQUIRE(refuse([](Blob& b) { put_i32(b, blob_layer_offset(3) + 4, 128); }) ==
            "layer 3 (encoder.conv4): output zero point 128 outside [-128, 127]");
    REQUIRE(refuse([](Blob& b) { put_i32(b, blob_layer_offset(9) + 4, -129); }) ==
            "layer 9 (decoder.deconv4): output zero point -129 outside [-128, 127]");
    REQUIRE(refuse([](Blob& b) { put_i32(b, blob_layer_offset(9) + 4, -128); }) == "accepted");
  }
  SECTION("shifts") {
    REQUIRE(refuse([](Blob& b) { put_i32(b, shift_at(1, 5), -32); }) ==
            "layer 1 (encoder.conv2) channel 5: shift -32 outside [-31, 30]");
    REQUIRE(refuse([](Blob& b) { put_i32(b, shift_at(1, 5), 31); }) ==
            "layer 1 (encoder.conv2) channel 5: shift 31 outside [-31, 30]");
    REQUIRE(refuse([](Blob& b) { put_i32(b, shift_at(1, 5), std::numeric_limits<std::int32_t>::min()); }) ==
            "layer 1 (encoder.conv2) channel 5: shift -2147483648 outside [-31, 30]");
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(1, 5), 1 << 30), put_i32(b, shift_at(1, 5), -31); }) == "accepted");
  }
  SECTION("left shifts are bounded by the accumulator") {
    // conv4: (0 + 66,584,576) * 2^5 < 2^31 <= ... * 2^6.
    const auto with = [&](std::size_t l, std::int32_t bias, std::int32_t shift) {
      return refuse([=](Blob& b) {
        put_i32(b, bias_at(l, 0), bias);
        put_i32(b, multiplier_at(l, 0), 1 << 30);
        put_i32(b, shift_at(l, 0), shift);
      });
    };
    REQUIRE(with(3, 0, 5) == "accepted");
    REQUIRE(with(3, 524'287, 5) == "accepted");
    REQUIRE(with(3, 524'288, 5) ==
            "layer 3 (encoder.conv4) channel 0: bias 524288 with shift 5 can overflow the int32 accumulator "
            "((|bias| + 66584576) * 2^5 >= 2^31)");
    REQUIRE(starts_with(with(3, 0, 6), "layer 3 (encoder.conv4) channel 0: bias 0 with shift 6 can overflow"));
    REQUIRE(with(5, 0, 11) == "accepted");  // fc1: 32 taps
    REQUIRE(starts_with(with(5, 0, 12), "layer 5 (decoder.fc1) channel 0: bias 0 with shift 12 can overflow"));
    // Without a left shift only the sum itself must fit.
    REQUIRE(starts_with(with(3, std::numeric_limits<std::int32_t>::min(), -1),
                        "layer 3 (encoder.conv4) channel 0: bias -2147483648 with shift -1 can overflow"));
    REQUIRE(with(3, 2'147'483'647 - 66'584'576, 0) == "accepted");
    REQUIRE(starts_with(with(3, 2'147'483'647 - 66'584'575, 0), "layer 3 (encoder.conv4) channel 0: bias"));
  }
  SECTION("multipliers") {
    const std::string why = "layer 6 (decoder.deconv1) channel 127: multiplier ";
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(6, 127), (1 << 30) - 1); }) ==
            why + "1073741823 not in [2^30, 2^31) (nor 0 with shift 0)");
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(6, 127), -(1 << 30)); }) ==
            why + "-1073741824 not in [2^30, 2^31) (nor 0 with shift 0)");
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(6, 127), 0), put_i32(b, shift_at(6, 127), -3); }) ==
            why + "0 not in [2^30, 2^31) (nor 0 with shift 0)");
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(6, 127), 0), put_i32(b, shift_at(6, 127), 0); }) == "accepted");
    REQUIRE(refuse([](Blob& b) { put_i32(b, multiplier_at(6, 127), std::numeric_limits<std::int32_t>::max()); }) ==
            "accepted");
  }
  SECTION("weights") {
    const std::size_t w = 12'345;
    REQUIRE(refuse([&](Blob& b) { b[blob_weights_offset(7) + w] = 0x80; }) ==
            "layer 7 (decoder.deconv2): weight 12345 is -128 (symmetric weights are in [-127, 127])");
    REQUIRE(refuse([&](Blob& b) { b[kBlobSigmoidOffset - 1] = 0x80; }) ==
            "layer 9 (decoder.deconv4): weight 3455 is -128 (symmetric weights are in [-127, 127])");
    REQUIRE(refuse([&](Blob& b) { b[blob_weights_offset(0)] = 0x81; }) == "accepted");  // -127
  }
  SECTION("scales") {
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 0.0f, -0.0f,
                         -1.0f, -std::numeric_limits<float>::infinity()};
    for (const float s : bad) {
      INFO("scale " << s);
      REQUIRE(starts_with(refuse([=](Blob& b) { put_f32(b, blob_layer_offset(2), s); }),
                          "layer 2 (encoder.conv3): output scale "));
      REQUIRE(refuse([=](Blob& b) { put_f32(b, scale_at(8, 31), s); }).ends_with("is not finite and positive"));
    }
    REQUIRE(refuse([](Blob& b) { put_f32(b, scale_at(8, 31), 0.0f); }) ==
            "layer 8 (decoder.deconv3) channel 31: weight scale 0 is not finite and positive");
    REQUIRE(refuse([](Blob& b) { put_f32(b, scale_at(8, 31), std::numeric_limits<float>::denorm_min()); }) == "accepted");
  }
  SECTION("sigmoid table") {
    REQUIRE(refuse([](Blob& b) { b[kBlobSigmoidOffset + 100] = 255, b[kBlobSigmoidOffset + 101] = 0; }) ==
            "sigmoid table decreases at index 101 (255 -> 0)");
    REQUIRE(refuse([](Blob& b) { b[kBlobSigmoidOffset] = 0; }) == "accepted");
  }
}

TEST_CASE("model blob: a refused blob yields no model") {
  const auto r = parse_model({});
  REQUIRE(!r.ok());
  REQUIRE(r.error() == "truncated: 0 bytes, expected 4342812");
  const Blob junk(kBlobBytes, 0x5A);
  REQUIRE(parse_error(junk) == "bad magic: not an ERMQ blob");
}
