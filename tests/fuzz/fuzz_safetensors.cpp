// libFuzzer target for the safetensors reader (runtime/host/model_io/safetensors.hpp,
// parse_safetensors; read_safetensors is the same after reading the file): model files come
// from outside. Whatever the bytes, it must return a file or a failure -- never throw (it turns
// cli::InputError and std::bad_alloc into failures; anything else escaping is a finding), crash,
// read out of bounds, hit undefined behaviour or leak -- and a failure is one line naming the
// source. A file it accepts is what the header promises: tensors in data-buffer order covering
// it exactly, each of product(shape) x dtype size bytes; f32_tensor reads every F32 tensor at its
// shape. And it is what was read: serialize_safetensors of its tensors and metadata succeeds,
// parses back to the same names, dtypes, shapes, bytes and metadata, and serialising that gives
// the same bytes (the writer's layout is canonical).
//
// The first input byte picks a mode:
//   bit 0 = 0  raw: the rest of the input is the file (length field, header, buffer).
//   bit 0 = 1  built: the rest up to the first NUL byte is the header's JSON and the bytes after
//              it the data buffer; the 8-byte length is the header's (bit 1: padded with spaces
//              to a multiple of 8, as the Python library writes it).
// Seeds (corpus_safetensors/): small files in the writer's layout (the project's tensor names,
// several dtypes, metadata, a scalar, a zero-size tensor), the real VAE file's header over a
// truncated buffer, and one file per check.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/host/model_io/safetensors.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm::model_io;

constexpr const char* kSource = "fuzz.safetensors";

struct Entry {
  Dtype dtype;
  Shape shape;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Entry&) const = default;
};

std::map<std::string, Entry> entries(const SafetensorsFile& f) {
  std::map<std::string, Entry> out;
  for (const TensorInfo& t : f.tensors) {
    const auto b = f.bytes(t);
    out.emplace(t.name, Entry{t.dtype, t.shape, {b.begin(), b.end()}});
  }
  return out;
}

std::vector<std::uint8_t> serialize(const SafetensorsFile& f) {
  std::vector<TensorView> views;
  for (const TensorInfo& t : f.tensors) views.push_back({t.name, t.dtype, t.shape, f.bytes(t)});
  const auto bytes = serialize_safetensors(views, f.metadata);
  if (!bytes.ok()) erm::fuzz::fail("serialize_safetensors refuses what parse_safetensors accepted", bytes.error());
  return bytes.value();
}

void check(std::span<const std::uint8_t> file) {
  const auto r = parse_safetensors(file, kSource);
  if (!r.ok()) {
    const std::string& e = r.error();
    if (e.empty() || e.find('\n') != std::string::npos) erm::fuzz::fail("a failure that is not one line", e);
    if (e.compare(0, std::string_view(kSource).size(), kSource) != 0) erm::fuzz::fail("a failure that does not name the source", e);
    return;
  }
  const SafetensorsFile& f = r.value();
  ERM_FUZZ_CHECK(r.error().empty() && f.source == kSource);
  std::uint64_t covered = 0;
  std::map<std::string, int> names;
  for (const TensorInfo& t : f.tensors) {
    ERM_FUZZ_CHECK(t.offset == covered);  // in buffer order, no holes or overlaps
    std::uint64_t n = dtype_size(t.dtype);
    for (const auto d : t.shape) n *= d;  // cannot overflow: the reader checked
    ERM_FUZZ_CHECK(t.size == n);
    covered += t.size;
    ERM_FUZZ_CHECK(f.bytes(t).size() == t.size);
    ERM_FUZZ_CHECK(f.find(t.name) == &t);
    ERM_FUZZ_CHECK(t.name != "__metadata__" && ++names[t.name] == 1);
    if (t.dtype == Dtype::f32) {
      const auto values = f32_tensor(f, t.name, t.shape);
      ERM_FUZZ_CHECK(values.ok() && values.value().size() == t.size / 4);
    }
  }
  ERM_FUZZ_CHECK(covered == f.data.size());

  const std::vector<std::uint8_t> once = serialize(f);
  const auto back = parse_safetensors(once, "written");
  if (!back.ok()) erm::fuzz::fail("the writer's file does not read back", back.error());
  ERM_FUZZ_CHECK(entries(back.value()) == entries(f));
  ERM_FUZZ_CHECK(back.value().metadata == f.metadata);
  ERM_FUZZ_CHECK(serialize(back.value()) == once);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    check({});
    return 0;
  }
  const std::uint8_t mode = data[0];
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  if ((mode & 1) == 0) {
    check(rest);
    return 0;
  }
  const auto nul = std::find(rest.begin(), rest.end(), std::uint8_t{0});
  std::vector<std::uint8_t> header(rest.begin(), nul);
  if ((mode & 2) != 0) header.resize((header.size() + 7) / 8 * 8, ' ');
  std::vector<std::uint8_t> file(8);
  for (std::size_t i = 0; i < 8; ++i) file[i] = static_cast<std::uint8_t>(header.size() >> (8 * i));
  file.insert(file.end(), header.begin(), header.end());
  if (nul != rest.end()) file.insert(file.end(), nul + 1, rest.end());
  check(file);
  return 0;
}
