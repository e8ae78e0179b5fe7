// libFuzzer target for the .ermq loader (algorithms/int8/model_blob.hpp): parse_model must
// never crash, read out of bounds, hit undefined behaviour or leak, whatever the bytes, and a
// blob it accepts must be exactly what it read (re-serialising gives the same bytes).
//
// A valid blob is 4.3 MB, so raw fuzz inputs would only ever reach the size check. The first
// input byte therefore picks a mode:
//   bit 0 = 0  raw: the rest of the input is the blob (header, descriptor and size checks).
//   bit 0 = 1  patched: the blob is a valid one (random_valid_model(kFuzzSeed)), edited by the
//              rest of the input:
//     bit 1    recompute the CRC after the edits, so the value checks, not the CRC, must refuse
//     bit 2    the next 4 bytes (u32 LE) set the length: value mod (kBlobBytes + 64); bytes past
//              the blob's end are zero (truncation, trailing bytes)
//     then     6-byte edits {region u8, offset u32 LE, xor u8}: region mod kRegions picks one of
//              the areas below, offset mod its length the byte, which is XOR-ed. The areas make
//              the small, meaningful fields as likely to be hit as the 4.3 M weights.
// Seeds for each mode are in corpus_model_blob/, named for what they reach (raw_* header and
// descriptor cases; patched_* one per check, "resealed" = CRC recomputed); run_all.sh runs it (target model_blob).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "algorithms/int8/model_blob.hpp"
#include "hal/base/crc32.hpp"
#include "tests/fuzz/random_int8_model.hpp"

namespace {

using erm::int8::kBlobBytes;
using erm::int8::kLayerCount;

constexpr std::uint64_t kFuzzSeed = 1;
constexpr std::size_t kPadBytes = 64;

struct Area {
  std::size_t begin, length;
};

// header+descriptor; per layer its head and channel records, then its weights; the sigmoid
// table; the CRC; anywhere.
std::vector<Area> make_areas() {
  using namespace erm::int8;
  std::vector<Area> areas{{0, kBlobParamsOffset}};
  for (std::size_t l = 0; l < kLayerCount; ++l) {
    areas.push_back({blob_layer_offset(l), blob_weights_offset(l) - blob_layer_offset(l)});
    areas.push_back({blob_weights_offset(l), kLayers[l].weight_count()});
  }
  areas.push_back({kBlobSigmoidOffset, 256});
  areas.push_back({kBlobCrcOffset, 4});
  areas.push_back({0, kBlobBytes});
  return areas;
}

// Resealing without a pass over 4.3 MB. CRC-32 is affine in the message: for equal lengths
// crc(M ^ E) = crc(M) ^ raw(E), raw being the register without the initial and final XOR, and
// raw(byte x, then k zero bytes) = raw(x) * x^(8k) mod P (zlib's crc32_combine arithmetic).
constexpr std::uint32_t kPoly = 0xEDB8'8320U;

// a * b mod P, reflected; a != 0.
std::uint32_t mul_mod_p(std::uint32_t a, std::uint32_t b) {
  std::uint32_t m = 1U << 31, p = 0;
  for (;;) {
    if ((a & m) != 0) {
      p ^= b;
      if ((a & (m - 1)) == 0) return p;
    }
    m >>= 1;
    b = (b & 1U) != 0 ? (b >> 1) ^ kPoly : b >> 1;
  }
}

// x^(8 * bytes) mod P.
std::uint32_t x_pow_8n(std::size_t bytes) {
  std::uint32_t result = 1U << 31;  // x^0
  std::uint32_t square = 1U << 23;  // x^8 (reflected: x^i is bit 31 - i)
  for (; bytes != 0; bytes >>= 1, square = mul_mod_p(square, square))
    if ((bytes & 1) != 0) result = mul_mod_p(square, result);
  return result;
}

// raw() of a message of `length` bytes that is zero but for `x` at `at`.
std::uint32_t crc_delta(std::size_t at, std::uint8_t x, std::size_t length) {
  std::uint32_t c = x;
  for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? (c >> 1) ^ kPoly : c >> 1;
  return mul_mod_p(x_pow_8n(length - 1 - at), c);
}

struct State {
  std::vector<std::uint8_t> pristine, work;  // work = pristine between runs
  std::vector<Area> areas;
};

State& state() {
  static State s = [] {
    State st;
    st.pristine = erm::int8::serialize_model(erm::int8::testing::random_valid_model(kFuzzSeed));
    if (st.pristine.size() != kBlobBytes || !erm::int8::parse_model(st.pristine).ok()) std::abort();
    st.pristine.resize(kBlobBytes + kPadBytes, 0);
    st.work = st.pristine;
    st.areas = make_areas();
    // The shortcut against the real thing, once.
    auto probe = st.pristine;
    const std::size_t at = 1234;
    probe[at] ^= 0x5A;
    const auto n = erm::int8::kBlobCrcOffset;
    if ((erm::base::crc32_update(0, std::span(st.pristine).first(n)) ^ crc_delta(at, 0x5A, n)) !=
        erm::base::crc32_update(0, std::span(probe).first(n)))
      std::abort();
    return st;
  }();
  return s;
}

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

// What an accepted blob must satisfy.
void check(std::span<const std::uint8_t> blob) {
  const auto r = erm::int8::parse_model(blob);
  if (r.ok() == !r.error().empty()) std::abort();  // exactly one of model and reason
  if (r.ok()) {
    const auto again = erm::int8::serialize_model(r.value());
    if (again.size() != blob.size() || !std::equal(again.begin(), again.end(), blob.begin())) std::abort();
    if (!erm::int8::validate_model(r.value()).empty()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    check({});
    return 0;
  }
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if ((mode & 1) == 0) {
    check({data, size});
    return 0;
  }

  State& s = state();
  std::size_t length = kBlobBytes;
  if ((mode & 4) != 0 && size >= 4) {
    length = read_u32(data) % (kBlobBytes + kPadBytes);
    data += 4;
    size -= 4;
  }
  constexpr std::size_t kCrcAt = erm::int8::kBlobCrcOffset;
  std::vector<std::size_t> touched;
  std::uint32_t crc = read_u32(s.pristine.data() + kCrcAt);
  for (; size >= 6; data += 6, size -= 6) {
    const Area& area = s.areas[data[0] % s.areas.size()];
    const std::size_t at = area.begin + read_u32(data + 1) % area.length;
    if (data[5] == 0) continue;
    s.work[at] ^= data[5];
    touched.push_back(at);
    if (at < kCrcAt) crc ^= crc_delta(at, data[5], kCrcAt);
  }
  if ((mode & 2) != 0)
    for (std::size_t i = 0; i < 4; ++i) s.work[kCrcAt + i] = static_cast<std::uint8_t>(crc >> (8 * i));

  check(std::span(s.work).first(length));

  // Undo, so the next run starts from the valid blob without a 4 MB copy.
  for (const std::size_t at : touched) s.work[at] = s.pristine[at];
  for (std::size_t i = 0; i < 4; ++i) s.work[kCrcAt + i] = s.pristine[kCrcAt + i];
  return 0;
}
