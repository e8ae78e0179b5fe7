#include <algorithm>
#include <fstream>
#include <limits>
#include <new>
#include <string>

#include "hal/base/little_endian.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/model_io/printable.hpp"
#include "runtime/host/model_io/safetensors.hpp"

namespace erm::model_io {
using base::load_f32_le;
using base::load_le;

using cli::InputError;
using cli::JsonField;
using cli::JsonValue;

const TensorInfo* SafetensorsFile::find(std::string_view name) const noexcept {
  for (const auto& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::span<const std::uint8_t> SafetensorsFile::bytes(const TensorInfo& tensor) const noexcept {
  return std::span<const std::uint8_t>(data).subspan(tensor.offset, tensor.size);
}

std::string format_shape(const Shape& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + "]";
}

namespace {

// "[begin, end]", for messages.
std::string interval(std::uint64_t begin, std::uint64_t end) {
  std::string out = "[";
  out += std::to_string(begin);
  out += ", ";
  out += std::to_string(end);
  out += ']';
  return out;
}

// Internally every check throws InputError; parse_safetensors turns it into the failed Expected.
[[noreturn]] void fail(const std::string& source, const std::string& problem) {
  throw InputError(source + ": " + problem);
}

std::uint64_t element_count(const JsonField& shape_field, const Shape& shape) {
  std::uint64_t n = 1;
  for (const auto d : shape) {
    if (d != 0 && n > std::numeric_limits<std::uint64_t>::max() / d) shape_field.fail("element count overflows 64 bits");
    n *= d;
  }
  return n;
}

// One header entry. `field` is rooted at the tensor, so its messages read
// "file: tensor 'name': shape[1]: ...".
TensorInfo parse_tensor(const std::string& name, const JsonField& field, std::uint64_t data_size) {
  field.allow_only({"dtype", "shape", "data_offsets"});  // also: "expected an object"
  TensorInfo t;
  t.name = name;

  const JsonField dtype_field = field.at("dtype");
  const std::string& dtype_name_text = dtype_field.as_string();
  const auto dtype = parse_dtype(dtype_name_text);
  if (!dtype) dtype_field.fail("unknown dtype " + cli::quote(dtype_name_text));
  t.dtype = *dtype;

  const JsonField shape_field = field.at("shape");
  for (const auto& dim : shape_field.elements()) {
    t.shape.push_back(static_cast<std::uint64_t>(dim.integer_in(0, std::numeric_limits<std::int64_t>::max())));
  }
  const std::uint64_t elements = element_count(shape_field, t.shape);
  if (elements > std::numeric_limits<std::uint64_t>::max() / dtype_size(t.dtype)) {
    shape_field.fail("byte size overflows 64 bits");
  }
  const std::uint64_t needed = elements * dtype_size(t.dtype);

  const JsonField offsets = field.at("data_offsets");
  offsets.expect_size(2);
  const auto max = std::numeric_limits<std::int64_t>::max();
  const auto begin = static_cast<std::uint64_t>(offsets.index(0).integer_in(0, max));
  const auto end = static_cast<std::uint64_t>(offsets.index(1).integer_in(0, max));
  const std::string range = interval(begin, end);
  if (end < begin) offsets.fail(range + ": end is before begin");
  if (end > data_size) {
    offsets.fail(range + ": end " + std::to_string(end) + " is beyond the " + std::to_string(data_size) +
                 "-byte data buffer");
  }
  if (end - begin != needed) {
    offsets.fail(range + " holds " + std::to_string(end - begin) + " bytes, but " + std::string(dtype_name(t.dtype)) +
                 " " + format_shape(t.shape) + " needs " + std::to_string(needed));
  }
  t.offset = begin;
  t.size = end - begin;
  return t;
}

// Members are walked by hand, not with JsonField::members(), so a key with a newline in it is
// escaped in the message path.
Metadata parse_metadata(const JsonValue& value, const std::string& source) {
  const JsonField field(value, source, "__metadata__");
  if (value.kind() != JsonValue::Kind::object) field.fail(std::string("expected an object, got ") + cli::kind_name(value.kind()));
  Metadata out;
  for (const auto& [key, member] : value.object()) {
    out.emplace(key, JsonField(member, source, "__metadata__." + printable(key)).as_string());
  }
  return out;
}

// The spec wants the buffer covered exactly: sorted by offset, each tensor starts where the
// previous one ended, and the last ends at the buffer's end. Zero-size tensors may share an
// offset with their neighbours.
void check_coverage(const std::string& source, std::vector<TensorInfo>& tensors, std::uint64_t data_size) {
  std::stable_sort(tensors.begin(), tensors.end(), [](const TensorInfo& a, const TensorInfo& b) {
    return a.offset != b.offset ? a.offset < b.offset : a.size < b.size;
  });
  std::uint64_t covered = 0;
  const TensorInfo* previous = nullptr;
  for (const auto& t : tensors) {
    const std::string range = interval(t.offset, t.offset + t.size);
    if (t.offset < covered) {
      fail(source, tensor_label(t.name) + ": data_offsets: " + range + " overlaps " + tensor_label(previous->name) + " [" +
                       std::to_string(previous->offset) + ", " + std::to_string(covered) + "]");
    }
    if (t.offset > covered) {
      fail(source, tensor_label(t.name) + ": data_offsets: " + range + " leaves a hole: bytes [" + std::to_string(covered) +
                       ", " + std::to_string(t.offset) + ") of the data buffer belong to no tensor");
    }
    covered = t.offset + t.size;
    previous = &t;
  }
  if (covered != data_size) {
    fail(source, std::to_string(data_size - covered) + " trailing bytes: the tensors end at " + std::to_string(covered) +
                     " but the data buffer is " + std::to_string(data_size) + " bytes");
  }
}

SafetensorsFile parse(std::span<const std::uint8_t> file, const std::string& source) {
  if (file.size() < 8) {
    fail(source, "file is " + std::to_string(file.size()) + " bytes, too short for the 8-byte header length");
  }
  const auto header_size = load_le<std::uint64_t>(file.data());
  if (header_size > kMaxHeaderBytes) {
    fail(source, "header length " + std::to_string(header_size) + " is over the limit of " +
                     std::to_string(kMaxHeaderBytes) + " bytes");
  }
  const std::uint64_t after_length = file.size() - 8;
  if (header_size > after_length) {
    fail(source, "header length " + std::to_string(header_size) + " is more than the " + std::to_string(after_length) +
                     " bytes after it");
  }
  // The Rust library refuses headers not starting with '{' (leading spaces, a byte-order
  // mark); so do we, which also gives a clear message for N = 0.
  const std::string_view header(reinterpret_cast<const char*>(file.data() + 8), static_cast<std::size_t>(header_size));
  if (header.empty() || header.front() != '{') fail(source, "header does not start with '{'");
  const JsonValue root = cli::parse_json(header, source + ": header");  // "file: header:1:17: ..."

  SafetensorsFile out;
  out.source = source;
  const std::uint64_t data_size = after_length - header_size;
  for (const auto& [name, value] : root.object()) {
    if (name == "__metadata__") {
      out.metadata = parse_metadata(value, source);
    } else {
      // Duplicate names never get here: the JSON reader refuses duplicate keys.
      out.tensors.push_back(parse_tensor(name, JsonField(value, source + ": " + tensor_label(name)), data_size));
    }
  }
  check_coverage(source, out.tensors, data_size);
  const auto data = file.subspan(static_cast<std::size_t>(8 + header_size));
  out.data.assign(data.begin(), data.end());
  return out;
}

}  // namespace

base::Expected<SafetensorsFile> parse_safetensors(std::span<const std::uint8_t> file, const std::string& source) {
  try {
    return base::Expected<SafetensorsFile>::success(parse(file, source));
  } catch (const InputError& e) {
    return base::Expected<SafetensorsFile>::failure(e.what());
  } catch (const std::bad_alloc&) {
    return base::Expected<SafetensorsFile>::failure(source + ": out of memory while reading");
  }
}

base::Expected<SafetensorsFile> read_safetensors(const std::string& path) {
  using Result = base::Expected<SafetensorsFile>;
  // A regular file of known size only: a directory opens happily as an ifstream, and a device
  // or FIFO has no size to check before the whole of it is read.
  cli::InputFile info;
  if (auto problem = cli::input_file_problem(path, cli::kMaxModelFileBytes, "a model file", &info))
    return Result::failure(*problem);
  if (!info.regular) return Result::failure(path + ": not a regular file");
  const std::uint64_t size = info.size;
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result::failure(path + ": cannot open file");
  std::vector<std::uint8_t> bytes;
  try {
    bytes.resize(static_cast<std::size_t>(size));
  } catch (const std::bad_alloc&) {
    return Result::failure(path + ": out of memory for " + std::to_string(size) + " bytes");
  }
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) return Result::failure(path + ": read error");
  return parse_safetensors(bytes, path);
}

base::Expected<std::vector<float>> f32_tensor(const SafetensorsFile& file, std::string_view name, const Shape& expected_shape) {
  using Result = base::Expected<std::vector<float>>;
  const TensorInfo* t = file.find(name);
  const std::string expected = "F32 " + format_shape(expected_shape);
  if (!t) return Result::failure(file.source + ": " + tensor_label(name) + ": missing (expected " + expected + ")");
  if (t->dtype != Dtype::f32 || t->shape != expected_shape) {
    return Result::failure(file.source + ": " + tensor_label(name) + ": expected " + expected + ", got " +
                           std::string(dtype_name(t->dtype)) + " " + format_shape(t->shape));
  }
  const auto bytes = file.bytes(*t);
  std::vector<float> values(bytes.size() / 4);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = load_f32_le(bytes.data() + 4 * i);
  return Result::success(std::move(values));
}

}  // namespace erm::model_io
