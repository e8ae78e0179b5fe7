#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hal/base/little_endian.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/model_io/safetensors.hpp"

using namespace erm::model_io;
using namespace erm::base;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("erm_test_safetensors_" + name)).string();
}

Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void append(Bytes& out, std::string_view text) { out.insert(out.end(), text.begin(), text.end()); }

// A file from raw header text (its length written as given, little-endian, byte by byte) and
// `data_size` data bytes 0, 1, 2, ...: independent of the writer, for the reader's tests.
Bytes file_with_header(std::string_view header, std::size_t data_size) {
  Bytes out;
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i, n >>= 8) out.push_back(static_cast<std::uint8_t>(n & 0xFF));
  append(out, header);
  for (std::size_t i = 0; i < data_size; ++i) out.push_back(static_cast<std::uint8_t>(i));
  return out;
}

// What the Python library writes for
//   save_file({"encoder.weight": float32 [[0, .5, 1], [1.5, 2, 2.5]], "decoder.bias": float32 [1, -2],
//              "step": int64 7}, path, metadata={"format": "pt"})
// worked out by hand from the format: "__metadata__" first; the int64 tensor before the
// float32 ones (descending alignment), those by name; compact JSON, 222 bytes, padded with two
// spaces to 224 = 0xE0; then the data in that order.
const Bytes& hand_built() {
  static const Bytes bytes = [] {
    Bytes b = {0xE0, 0, 0, 0, 0, 0, 0, 0};
    append(b,
           "{\"__metadata__\":{\"format\":\"pt\"},"
           "\"step\":{\"dtype\":\"I64\",\"shape\":[],\"data_offsets\":[0,8]},"
           "\"decoder.bias\":{\"dtype\":\"F32\",\"shape\":[2],\"data_offsets\":[8,16]},"
           "\"encoder.weight\":{\"dtype\":\"F32\",\"shape\":[2,3],\"data_offsets\":[16,40]}}"
           "  ");
    const Bytes data = {
        7, 0, 0, 0, 0, 0, 0, 0,              // step: int64 7
        0, 0, 0x80, 0x3F, 0, 0, 0, 0xC0,     // decoder.bias: 1.0f, -2.0f
        0, 0, 0, 0, 0, 0, 0, 0x3F,           // encoder.weight: 0.0f, 0.5f,
        0, 0, 0x80, 0x3F, 0, 0, 0xC0, 0x3F,  //   1.0f, 1.5f,
        0, 0, 0, 0x40, 0, 0, 0x20, 0x40,     //   2.0f, 2.5f
    };
    b.insert(b.end(), data.begin(), data.end());
    return b;
  }();
  return bytes;
}
constexpr std::size_t kHandBuiltHeader = 224;

// The same tensors as writer input, deliberately not in layout order.
struct SampleTensors {
  std::vector<float> weight{0.0f, 0.5f, 1.0f, 1.5f, 2.0f, 2.5f};
  std::vector<float> bias{1.0f, -2.0f};
  Bytes weight_bytes = f32_bytes(weight);
  Bytes bias_bytes = f32_bytes(bias);
  Bytes step_bytes{7, 0, 0, 0, 0, 0, 0, 0};
  std::vector<TensorView> views() const {
    return {{"encoder.weight", Dtype::f32, {2, 3}, weight_bytes},
            {"step", Dtype::i64, {}, step_bytes},
            {"decoder.bias", Dtype::f32, {2}, bias_bytes}};
  }
};

// Parses and expects failure; returns the message.
std::string parse_error(const Bytes& bytes, const std::string& source = "t.safetensors") {
  const auto r = parse_safetensors(bytes, source);
  REQUIRE_FALSE(r.ok());
  return r.error();
}

// Replaces the first occurrence of `from` with `to` (same length, so the header length and
// every offset stay valid) in a copy of the hand-built file.
Bytes patched(std::string_view from, std::string_view to) {
  REQUIRE(from.size() == to.size());
  Bytes b = hand_built();
  const std::string text(b.begin(), b.end());
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  std::copy(to.begin(), to.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
  return b;
}

}  // namespace

TEST_CASE("safetensors: dtype names and sizes") {
  REQUIRE(parse_dtype("F32") == Dtype::f32);
  REQUIRE(parse_dtype("BF16") == Dtype::bf16);
  REQUIRE(parse_dtype("BOOL") == Dtype::boolean);
  REQUIRE_FALSE(parse_dtype("f32").has_value());
  REQUIRE_FALSE(parse_dtype("F4").has_value());
  REQUIRE(dtype_size(Dtype::f64) == 8);
  REQUIRE(dtype_size(Dtype::f16) == 2);
  REQUIRE(dtype_size(Dtype::f8_e4m3) == 1);
  for (int i = 0; i <= static_cast<int>(Dtype::u64); ++i) {
    const auto d = static_cast<Dtype>(i);
    REQUIRE(parse_dtype(dtype_name(d)) == d);
  }
}

TEST_CASE("safetensors: a file built byte by byte as the Python library lays it out reads correctly") {
  REQUIRE(hand_built().size() == 8 + kHandBuiltHeader + 40);
  const auto path = temp_path("hand_built.safetensors");
  write_file(path, hand_built());
  const auto r = read_safetensors(path);
  REQUIRE(r.ok());
  const auto& f = r.value();
  REQUIRE(f.source == path);
  REQUIRE(f.metadata == Metadata{{"format", "pt"}});
  REQUIRE(f.data.size() == 40);
  REQUIRE(f.tensors.size() == 3);
  // In data order.
  REQUIRE(f.tensors[0].name == "step");
  REQUIRE(f.tensors[0].dtype == Dtype::i64);
  REQUIRE(f.tensors[0].shape.empty());
  REQUIRE((f.tensors[0].offset == 0 && f.tensors[0].size == 8));
  REQUIRE(f.tensors[1].name == "decoder.bias");
  REQUIRE((f.tensors[1].offset == 8 && f.tensors[1].size == 8));
  REQUIRE(f.tensors[2].name == "encoder.weight");
  REQUIRE(f.tensors[2].shape == Shape{2, 3});
  REQUIRE((f.tensors[2].offset == 16 && f.tensors[2].size == 24));

  REQUIRE(f32_tensor(f, "encoder.weight", {2, 3}).value() == std::vector<float>{0.0f, 0.5f, 1.0f, 1.5f, 2.0f, 2.5f});
  REQUIRE(f32_tensor(f, "decoder.bias", {2}).value() == std::vector<float>{1.0f, -2.0f});
  const auto step = f.bytes(*f.find("step"));
  REQUIRE(load_le<std::uint64_t>(step.data()) == 7);
  REQUIRE(f.find("absent") == nullptr);
  std::filesystem::remove(path);
}

TEST_CASE("safetensors: the writer's file is byte for byte the hand-built one") {
  const SampleTensors s;
  const auto views = s.views();
  const auto path = temp_path("written.safetensors");
  const auto w = write_safetensors(path, views, {{"format", "pt"}});
  REQUIRE(w.ok());
  REQUIRE(w.value() == hand_built().size());
  REQUIRE(read_file(path) == hand_built());
  // No temporary left beside it (cli::AtomicOutput names them .NAME.tmp.PID.N).
  const std::string temp_prefix = "." + std::filesystem::path(path).filename().string() + ".tmp.";
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    REQUIRE(entry.path().filename().string().rfind(temp_prefix, 0) != 0);
  // Input order does not matter.
  const std::vector<TensorView> reversed(views.rbegin(), views.rend());
  REQUIRE(serialize_safetensors(reversed, {{"format", "pt"}}).value() == hand_built());
  // Overwriting replaces the file whole.
  REQUIRE(write_safetensors(path, std::vector<TensorView>{}, {}).ok());
  REQUIRE(read_file(path).size() == 16);
  std::filesystem::remove(path);
}

// The known answers in the Rust library's own tests (safetensors/src/tensor.rs:
// test_serialization, test_serialization_forced_alignement, test_empty), rebuilt from text.
TEST_CASE("safetensors: the writer matches the reference library's known answers") {
  const Bytes values = f32_bytes(std::vector<float>{0, 1, 2, 3, 4, 5});
  const auto expect = [&](std::string_view padded_header, const Bytes& data) {
    Bytes b = file_with_header(padded_header, 0);
    b.insert(b.end(), data.begin(), data.end());
    return b;
  };
  const std::vector<TensorView> attn_dot_0{{"attn.0", Dtype::f32, {1, 2, 3}, values}};
  REQUIRE(serialize_safetensors(attn_dot_0, {}).value() ==
          expect("{\"attn.0\":{\"dtype\":\"F32\",\"shape\":[1,2,3],\"data_offsets\":[0,24]}}", values));
  const std::vector<TensorView> attn0{{"attn0", Dtype::f32, {1, 1, 2, 3}, values}};
  REQUIRE(serialize_safetensors(attn0, {}).value() ==
          expect("{\"attn0\":{\"dtype\":\"F32\",\"shape\":[1,1,2,3],\"data_offsets\":[0,24]}}       ", values));
  REQUIRE(serialize_safetensors({}, {}).value() == expect("{}      ", {}));
  REQUIRE(serialize_safetensors({}, {{"framework", "pt"}}).value() ==
          expect("{\"__metadata__\":{\"framework\":\"pt\"}}     ", {}));
}

TEST_CASE("safetensors: writer then reader round-trips every dtype, odd names and metadata") {
  std::vector<Bytes> storage;
  std::vector<TensorView> views;
  for (int i = 0; i <= static_cast<int>(Dtype::u64); ++i) {
    const auto d = static_cast<Dtype>(i);
    const Shape shape{2, static_cast<std::uint64_t>(i % 3 + 1)};
    Bytes b(2 * (static_cast<std::size_t>(i % 3) + 1) * dtype_size(d));
    for (std::size_t k = 0; k < b.size(); ++k) b[k] = static_cast<std::uint8_t>(31 * k + static_cast<std::size_t>(i));
    storage.push_back(std::move(b));
    views.push_back({"t" + std::string(dtype_name(d)), d, shape, {}});
  }
  for (std::size_t i = 0; i < views.size(); ++i) views[i].bytes = storage[i];
  const Bytes scalar = f32_bytes(std::vector<float>{3.25f});
  views.push_back({"scalar", Dtype::f32, {}, scalar});
  views.push_back({"empty", Dtype::f32, {0, 4}, {}});
  views.push_back({"also empty", Dtype::u8, {3, 0}, {}});
  views.push_back({"quote\"back\\slash\nnewline\x01 ünïcødé ✓", Dtype::u8, {4}, storage[1]});
  const Metadata metadata{{"format", "pt"}, {"note", "tab\there, \"quoted\", ✓"}, {"", "empty key"}};

  const auto path = temp_path("roundtrip.safetensors");
  const auto written = write_safetensors(path, views, metadata);
  INFO(written.error());
  REQUIRE(written.ok());
  const auto f = read_safetensors(path).value();
  REQUIRE(f.metadata == metadata);
  REQUIRE(f.tensors.size() == views.size());
  for (const auto& v : views) {
    const TensorInfo* t = f.find(v.name);
    REQUIRE(t != nullptr);
    REQUIRE(t->dtype == v.dtype);
    REQUIRE(t->shape == v.shape);
    const auto got = f.bytes(*t);
    REQUIRE(Bytes(got.begin(), got.end()) == Bytes(v.bytes.begin(), v.bytes.end()));
  }
  REQUIRE(f32_tensor(f, "scalar", {}).value() == std::vector<float>{3.25f});
  // Larger dtypes first, so every tensor is aligned to its element size in the file.
  const std::uint64_t data_start = read_file(path).size() - f.data.size();
  REQUIRE(data_start % 8 == 0);
  for (const auto& t : f.tensors) REQUIRE((data_start + t.offset) % dtype_size(t.dtype) == 0);
  REQUIRE(f.tensors.front().dtype == Dtype::u64);
  std::filesystem::remove(path);
}

TEST_CASE("safetensors: every truncation of a file is refused, never a crash") {
  const Bytes& full = hand_built();
  for (std::size_t n = 0; n < full.size(); ++n) {
    const Bytes prefix(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const auto r = parse_safetensors(prefix, "cut.safetensors");
    INFO("prefix of " << n << " bytes");
    REQUIRE_FALSE(r.ok());
    REQUIRE(r.error().rfind("cut.safetensors: ", 0) == 0);
    REQUIRE(r.error().find('\n') == std::string::npos);
    if (n < 8) REQUIRE_THAT(r.error(), Catch::Contains("too short for the 8-byte header length"));
    else if (n < 8 + kHandBuiltHeader) REQUIRE_THAT(r.error(), Catch::Contains("header length 224 is more than the"));
    else REQUIRE_THAT(r.error(), Catch::Contains("is beyond the"));
  }
  // And through a real file, once.
  const auto path = temp_path("truncated.safetensors");
  write_file(path, Bytes(full.begin(), full.end() - 1));
  REQUIRE_THAT(read_safetensors(path).error(),
               Catch::Contains(path + ": tensor 'encoder.weight': data_offsets: [16, 40]: end 40 is beyond the 39-byte"));
  std::filesystem::remove(path);
  REQUIRE_THAT(read_safetensors(path).error(), Catch::StartsWith(path + ": cannot open file: "));
  const auto dir = std::filesystem::temp_directory_path().string();
  REQUIRE_THAT(read_safetensors(dir).error(), Catch::Equals(dir + ": is a directory, not a file"));
  REQUIRE_THAT(read_safetensors("/dev/zero").error(), Catch::Equals("/dev/zero: not a regular file"));
}

TEST_CASE("safetensors: extra bytes after the data are refused") {
  Bytes b = hand_built();
  b.push_back(0);
  REQUIRE_THAT(parse_error(b),
               Catch::Equals("t.safetensors: 1 trailing bytes: the tensors end at 40 but the data buffer is 41 bytes"));
}

TEST_CASE("safetensors: every single-bit flip is refused or harmless, never a crash") {
  const Bytes& full = hand_built();
  std::size_t refused = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes b = full;
      b[i] = static_cast<std::uint8_t>(b[i] ^ (1u << bit));
      const auto r = parse_safetensors(b, "flip.safetensors");
      INFO("byte " << i << " bit " << bit);
      if (i >= 8 + kHandBuiltHeader) {
        REQUIRE(r.ok());  // tensor data carries no checksum in this format
        continue;
      }
      if (!r.ok()) {
        ++refused;
        REQUIRE(r.error().rfind("flip.safetensors: ", 0) == 0);
      }
    }
  }
  // Most header flips break it; a few are harmless (a letter of a name or metadata value).
  REQUIRE(refused > 8 * kHandBuiltHeader * 3 / 4);
  // Flips in the length field: all but the lowest bits make the header overrun the file.
  for (int bit = 0; bit < 64; ++bit) {
    Bytes b = full;
    b[static_cast<std::size_t>(bit / 8)] = static_cast<std::uint8_t>(b[static_cast<std::size_t>(bit / 8)] ^ (1u << (bit % 8)));
    REQUIRE_FALSE(parse_safetensors(b, "flip.safetensors").ok());
  }
}

TEST_CASE("safetensors: corrupted header fields are refused naming the tensor and field") {
  struct Case {
    std::string_view from, to, message;
  };
  const Case cases[] = {
      {"\"F32\",\"shape\":[2]", "\"F33\",\"shape\":[2]", "tensor 'decoder.bias': dtype: unknown dtype 'F33'"},
      {"\"I64\"", "\"i64\"", "tensor 'step': dtype: unknown dtype 'i64'"},
      {"[2,3]", "[2,4]", "tensor 'encoder.weight': data_offsets: [16, 40] holds 24 bytes, but F32 [2, 4] needs 32"},
      {"[2,3]", "[2,-]", "t.safetensors: header:1:"},
      {"[2,3]", "[2.3]", "tensor 'encoder.weight': shape[0]: expected an integer, got 2.3"},
      {"[16,40]", "[16,48]", "tensor 'encoder.weight': data_offsets: [16, 48]: end 48 is beyond the 40-byte data buffer"},
      {"[16,40]", "[40,16]", "tensor 'encoder.weight': data_offsets: [40, 16]: end is before begin"},
      {"[8,16]", "[8,12]", "tensor 'decoder.bias': data_offsets: [8, 12] holds 4 bytes, but F32 [2] needs 8"},
      {"\"shape\":[2]", "\"shape\":\"2\"", "tensor 'decoder.bias': shape: expected an array, got a string"},
      {"\"dtype\":\"I64\"", "\"dtypf\":\"I64\"", "tensor 'step': unknown field 'dtypf'"},
      {"\"data_offsets\":[0,8]", "\"data_offsets\":[0,,]", "t.safetensors: header:1:"},
      {"\"format\":\"pt\"", "\"format\":1234", "t.safetensors: __metadata__.format: expected a string, got a number"},
  };
  for (const auto& c : cases) {
    INFO(c.from << " -> " << c.to);
    REQUIRE_THAT(parse_error(patched(c.from, c.to)), Catch::Contains(std::string(c.message)));
  }
}

TEST_CASE("safetensors: each header problem has its own message") {
  const auto error_of = [](std::string_view header, std::size_t data_size) {
    return parse_error(file_with_header(header, data_size));
  };
  using Catch::Contains;
  using Catch::Equals;

  SECTION("length field") {
    REQUIRE_THAT(parse_error(Bytes{1, 2, 3}), Equals("t.safetensors: file is 3 bytes, too short for the 8-byte header length"));
    Bytes huge = file_with_header("{}", 0);
    huge[3] = 0x01;  // 16 MiB of header: under the cap, but beyond the file
    REQUIRE_THAT(parse_error(huge), Contains("header length 16777218 is more than the 2 bytes after it"));
    huge[4] = 0x10;  // 64 GiB: over the cap, refused before any allocation
    REQUIRE_THAT(parse_error(huge), Contains("header length 68736253954 is over the limit of 100000000 bytes"));
    Bytes all_ones(16, 0xFF);
    REQUIRE_THAT(parse_error(all_ones), Contains("header length 18446744073709551615 is over the limit"));
  }
  SECTION("header text") {
    REQUIRE_THAT(error_of("", 0), Equals("t.safetensors: header does not start with '{'"));
    REQUIRE_THAT(error_of(" {}", 0), Contains("does not start with '{'"));
    REQUIRE_THAT(error_of("[]", 0), Contains("does not start with '{'"));
    REQUIRE_THAT(error_of("{\"a\":", 0), Contains("t.safetensors: header:1:6: expected a value"));
    REQUIRE_THAT(error_of("{} x", 0), Contains("header:1:4: unexpected text after the JSON value"));
    REQUIRE_THAT(error_of("{\"\xFF\":{}}", 0), Contains("header:1:3: invalid UTF-8 in string"));
    REQUIRE_THAT(error_of(std::string_view("{}\0\0", 4), 0), Contains("header:1:3:"));  // NUL padding is not whitespace
  }
  SECTION("a tensor entry") {
    REQUIRE_THAT(error_of(R"({"a":3})", 0), Equals("t.safetensors: tensor 'a': expected an object, got a number"));
    REQUIRE_THAT(error_of(R"({"a":{"shape":[],"data_offsets":[0,4]}})", 4),
                 Equals("t.safetensors: tensor 'a': missing field 'dtype'"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","data_offsets":[0,4]}})", 4), Contains("tensor 'a': missing field 'shape'"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[]}})", 4), Contains("tensor 'a': missing field 'data_offsets'"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":32,"shape":[],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': dtype: expected a string, got a number"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F4","shape":[],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': dtype: unknown dtype 'F4'"));
  }
  SECTION("shape") {
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[2,-1],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape[1]: must be in [0, 9223372036854775807], got -1"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1.5],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape[0]: expected an integer, got 1.5"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":["2"],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape[0]: expected a number, got a string"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":{},"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape: expected an array, got an object"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"U8","shape":[4294967296,4294967296],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape: element count overflows 64 bits"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[4611686018427387904],"data_offsets":[0,4]}})", 4),
                 Contains("tensor 'a': shape: byte size overflows 64 bits"));
  }
  SECTION("data_offsets") {
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0]}})", 4),
                 Contains("tensor 'a': data_offsets: expected 2 elements, got 1"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4,8]}})", 4),
                 Contains("tensor 'a': data_offsets: expected 2 elements, got 3"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[-4,0]}})", 4),
                 Contains("tensor 'a': data_offsets[0]: must be in [0, 9223372036854775807], got -4"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,"4"]}})", 4),
                 Contains("tensor 'a': data_offsets[1]: expected a number, got a string"));
    // Beyond int64 (and double precision): refused, not wrapped around.
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[18446744073709551616,4]}})", 4),
                 Contains("tensor 'a': data_offsets[0]: expected an integer, got"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[8,4]}})", 4),
                 Contains("tensor 'a': data_offsets: [8, 4]: end is before begin"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 4),
                 Equals("t.safetensors: tensor 'a': data_offsets: [4, 8]: end 8 is beyond the 4-byte data buffer"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,20]}})", 20),
                 Equals("t.safetensors: tensor 'a': data_offsets: [0, 20] holds 20 bytes, but F32 [2, 3] needs 24"));
  }
  SECTION("coverage of the data buffer") {
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                          R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                          12),
                 Equals("t.safetensors: tensor 'b': data_offsets: [4, 12] overlaps tensor 'a' [0, 8]"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                          R"("b":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
                          8),
                 Contains("tensor 'b': data_offsets: [0, 8] overlaps tensor 'a' [0, 8]"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                          R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                          12),
                 Equals("t.safetensors: tensor 'b': data_offsets: [8, 12] leaves a hole: bytes [4, 8) of the data "
                        "buffer belong to no tensor"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8),
                 Contains("tensor 'a': data_offsets: [4, 8] leaves a hole: bytes [0, 4)"));
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 8),
                 Equals("t.safetensors: 4 trailing bytes: the tensors end at 4 but the data buffer is 8 bytes"));
    REQUIRE_THAT(error_of("{}", 3), Contains("3 trailing bytes: the tensors end at 0"));
  }
  SECTION("names and metadata") {
    REQUIRE_THAT(error_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                          R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                          8),
                 Contains("t.safetensors: header:1:55: duplicate key 'a'"));
    REQUIRE_THAT(error_of(R"({"__metadata__":[]})", 0), Equals("t.safetensors: __metadata__: expected an object, got an array"));
    REQUIRE_THAT(error_of(R"({"__metadata__":{"k":null}})", 0),
                 Equals("t.safetensors: __metadata__.k: expected a string, got null"));
    // Names are arbitrary; the message stays one line.
    REQUIRE_THAT(error_of(R"({"a\nb\u0001":{"dtype":"F99","shape":[],"data_offsets":[0,4]}})", 4),
                 Equals(R"(t.safetensors: tensor 'a\nb\x01': dtype: unknown dtype 'F99')"));
    REQUIRE_THAT(error_of(R"({"__metadata__":{"k\n":1}})", 0),
                 Equals(R"(t.safetensors: __metadata__.k\n: expected a string, got a number)"));
  }
}

TEST_CASE("safetensors: files the reader accepts beyond what our writer makes") {
  // Unpadded header, tensors listed out of offset order (older writers), a scalar and
  // zero-size tensors sharing offsets with their neighbours, whitespace inside the JSON.
  const auto r = parse_safetensors(file_with_header(R"({ "b" : {"dtype":"F32","shape":[1],"data_offsets":[4,8]},)"
                                                    R"("z":{"dtype":"F64","shape":[0],"data_offsets":[4,4]},)"
                                                    R"("a":{"dtype":"I32","shape":[],"data_offsets":[0,4]},)"
                                                    R"("e":{"dtype":"U8","shape":[3,0],"data_offsets":[8,8]}}	 )"
                                                    "\n",
                                                    8),
                                   "x");
  REQUIRE(r.ok());
  const auto& f = r.value();
  REQUIRE(f.tensors.size() == 4);
  REQUIRE(f.tensors[0].name == "a");
  REQUIRE(f.tensors[1].name == "z");
  REQUIRE(f.tensors[2].name == "b");
  REQUIRE(f.tensors[3].name == "e");
  REQUIRE(f.metadata.empty());
  REQUIRE(f32_tensor(f, "b", {1}).value() == std::vector<float>{load_f32_le(f.data.data() + 4)});
  // An empty file: "{}" padded to 8.
  REQUIRE(parse_safetensors(file_with_header("{}      ", 0), "x").ok());
  // Offsets beyond 2^53, where doubles lose integers, are read exactly (and then refused for
  // being beyond this small buffer, with the exact number).
  REQUIRE_THAT(parse_error(file_with_header(R"({"a":{"dtype":"U8","shape":[1],"data_offsets":[9007199254740993,9007199254740994]}})", 0)),
               Catch::Contains("[9007199254740993, 9007199254740994]: end 9007199254740994 is beyond"));
}

TEST_CASE("safetensors: f32_tensor names the tensor, the expected and the actual type") {
  const auto f = parse_safetensors(hand_built(), "vae.safetensors").value();
  REQUIRE_THAT(f32_tensor(f, "encoder.weight", {3, 2}).error(),
               Catch::Equals("vae.safetensors: tensor 'encoder.weight': expected F32 [3, 2], got F32 [2, 3]"));
  REQUIRE_THAT(f32_tensor(f, "step", {}).error(),
               Catch::Equals("vae.safetensors: tensor 'step': expected F32 [], got I64 []"));
  REQUIRE_THAT(f32_tensor(f, "decoder.weight", {2}).error(),
               Catch::Equals("vae.safetensors: tensor 'decoder.weight': missing (expected F32 [2])"));
  // cli::value_or_throw turns a failure into the host tools' one-line error.
  REQUIRE_THROWS_MATCHES(erm::cli::value_or_throw(f32_tensor(f, "step", {})), erm::cli::InputError,
                         Catch::Message("vae.safetensors: tensor 'step': expected F32 [], got I64 []"));
}

TEST_CASE("safetensors: the writer refuses what it cannot write faithfully") {
  const Bytes four(4);
  using Catch::Equals;
  const std::vector<TensorView> dup{{"a", Dtype::f32, {1}, four}, {"a", Dtype::f32, {1}, four}};
  REQUIRE_THAT(serialize_safetensors(dup, {}).error(), Equals("tensor 'a': duplicate name"));
  const std::vector<TensorView> reserved{{"__metadata__", Dtype::f32, {1}, four}};
  REQUIRE_THAT(serialize_safetensors(reserved, {}).error(), Equals("tensor '__metadata__': the name is reserved for the metadata"));
  const std::vector<TensorView> short_data{{"w", Dtype::f32, {2, 1}, four}};
  REQUIRE_THAT(serialize_safetensors(short_data, {}).error(), Equals("tensor 'w': has 4 bytes, but F32 [2, 1] needs 8"));
  const std::vector<TensorView> newline{{"w\n", Dtype::f32, {2}, four}};
  REQUIRE_THAT(serialize_safetensors(newline, {}).error(), Equals(R"(tensor 'w\n': has 4 bytes, but F32 [2] needs 8)"));
  const std::vector<TensorView> overflow{{"w", Dtype::f64, {1ull << 62}, four}};
  REQUIRE_THAT(serialize_safetensors(overflow, {}).error(), Equals("tensor 'w': its shape's byte size overflows 64 bits"));
  const std::vector<TensorView> bad_utf8{{"w\xC3", Dtype::u8, {4}, four}};
  REQUIRE_THAT(serialize_safetensors(bad_utf8, {}).error(), Catch::Contains("not valid JSON text: header:1:4: invalid UTF-8 in string"));
  REQUIRE_THAT(serialize_safetensors({}, {{"k", "\xFF"}}).error(), Catch::Contains("invalid UTF-8"));

  // Nothing is left behind when the write fails.
  const auto dir = temp_path("no_such_dir");
  const auto r = write_safetensors(dir + "/m.safetensors", short_data);
  REQUIRE_THAT(r.error(), Equals(dir + "/m.safetensors: cannot write: tensor 'w': has 4 bytes, but F32 [2, 1] needs 8"));
  const std::vector<TensorView> good{{"w", Dtype::f32, {1}, four}};
  REQUIRE_THAT(write_safetensors(dir + "/m.safetensors", good).error(), Equals(dir + "/m.safetensors: cannot write: No such file or directory"));
  REQUIRE_FALSE(std::filesystem::exists(dir));
}
