#pragma once
// safetensors files (https://github.com/huggingface/safetensors), the weights format shared with
// PyTorch. Layout:
//   u64 N, little-endian          the header's length in bytes
//   N bytes of UTF-8 JSON         {"name": {"dtype": "F32", "shape": [2, 3],
//                                           "data_offsets": [begin, end]}, ...,
//                                  "__metadata__": {"key": "value", ...}}   (metadata optional)
//                                 padded with spaces; the Python library pads to a multiple of 8
//   the data buffer               every tensor's raw little-endian, row-major bytes, at
//                                 [begin, end) relative to the buffer's start
// The reader is strict: the buffer must be covered exactly, without holes, overlaps or trailing
// bytes, and every size must equal product(shape) x dtype size. Its errors are one line naming
// the file and, where there is one, the tensor and field:
//   "vae.safetensors: tensor 'encoder.conv1.weight': data_offsets: end 1600 is beyond the
//    1536-byte data buffer"
// The writer produces the bytes the Python library would for the same tensors and metadata.
// Host-side only: allocates, and the whole file is read into memory.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/base/expected.hpp"
#include "runtime/host/model_io/dtype.hpp"

namespace erm::model_io {

using Shape = std::vector<std::uint64_t>;             // outermost dimension first; {} is a scalar
using Metadata = std::map<std::string, std::string>;  // sorted, so written deterministically

// Headers longer than this are refused before anything is allocated for them (the Rust
// library's limit, so anything it reads, we read).
inline constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;

struct TensorInfo {
  std::string name;
  Dtype dtype = Dtype::f32;
  Shape shape;
  std::uint64_t offset = 0;  // into SafetensorsFile::data
  std::uint64_t size = 0;    // bytes
};

struct SafetensorsFile {
  std::string source;               // the path (or name) it was read from, for messages
  std::vector<TensorInfo> tensors;  // in data-buffer order
  Metadata metadata;
  std::vector<std::uint8_t> data;  // the data buffer

  const TensorInfo* find(std::string_view name) const noexcept;  // nullptr if absent
  std::span<const std::uint8_t> bytes(const TensorInfo& tensor) const noexcept;
};

// Reads and validates a whole file.
base::Expected<SafetensorsFile> read_safetensors(const std::string& path);

// The same for a file already in memory; `source` names it in messages.
base::Expected<SafetensorsFile> parse_safetensors(std::span<const std::uint8_t> file, const std::string& source);

// An F32 tensor's values, decoded from little-endian. Fails, naming the tensor, if it is
// absent, not F32, or not of `expected_shape`:
//   "vae.safetensors: tensor 'encoder.conv1.bias': expected F32 [32], got F32 [64]"
base::Expected<std::vector<float>> f32_tensor(const SafetensorsFile& file, std::string_view name, const Shape& expected_shape);

// "[32, 3, 4, 4]", "[]" for a scalar: for messages.
std::string format_shape(const Shape& shape);

// One tensor to write: its bytes are already in the file's layout (little-endian, row-major).
struct TensorView {
  std::string name;
  Dtype dtype = Dtype::f32;
  Shape shape;
  std::span<const std::uint8_t> bytes;
};

// Floats to little-endian bytes, for a TensorView.
std::vector<std::uint8_t> f32_bytes(std::span<const float> values);

// The whole file in memory, laid out as the Python library does: tensors sorted by descending
// dtype alignment, then by name (plain name order when all share a dtype), data in that order,
// "__metadata__" first in the header (omitted when empty), compact JSON padded with spaces to
// a multiple of 8. Fails on a duplicate name, the name "__metadata__", a byte count
// that is not product(shape) x dtype size, or a name or metadata string that is not UTF-8.
base::Expected<std::vector<std::uint8_t>> serialize_safetensors(std::span<const TensorView> tensors, const Metadata& metadata);

// Serializes and writes to `path` through a temporary file beside it, renamed into place, so
// `path` is either the old file or the complete new one. Returns the bytes written.
base::Expected<std::uint64_t> write_safetensors(const std::string& path, std::span<const TensorView> tensors,
                                                const Metadata& metadata = {});

}  // namespace erm::model_io
