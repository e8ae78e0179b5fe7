#include <algorithm>
#include <limits>
#include <set>
#include <string>

#include "hal/base/little_endian.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/model_io/printable.hpp"
#include "runtime/host/model_io/safetensors.hpp"

namespace erm::model_io {
using base::store_f32_le;
using base::store_le;

std::vector<std::uint8_t> f32_bytes(std::span<const float> values) {
  std::vector<std::uint8_t> out(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) store_f32_le(values[i], out.data() + 4 * i);
  return out;
}

namespace {

// A JSON string as serde_json (the Rust library's serializer) writes it: only '"', '\\' and
// control characters are escaped, the short forms where JSON has them, else \u00xx in lower
// case; everything else, including non-ASCII UTF-8, is copied as is.
void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          constexpr char kHex[] = "0123456789abcdef";
          out += "\\u00";
          out += kHex[c >> 4];
          out += kHex[c & 0xF];
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

std::string element_bytes_problem(const TensorView& t) {
  std::uint64_t n = dtype_size(t.dtype);
  for (const auto d : t.shape) {
    if (d != 0 && n > std::numeric_limits<std::uint64_t>::max() / d) return "its shape's byte size overflows 64 bits";
    n *= d;
  }
  if (n == t.bytes.size()) return "";
  return "has " + std::to_string(t.bytes.size()) + " bytes, but " + std::string(dtype_name(t.dtype)) + " " +
         format_shape(t.shape) + " needs " + std::to_string(n);
}

// The Python library's order (see dtype.hpp): descending alignment, then name.
std::vector<const TensorView*> layout_order(std::span<const TensorView> tensors) {
  std::vector<const TensorView*> order;
  for (const auto& t : tensors) order.push_back(&t);
  std::sort(order.begin(), order.end(), [](const TensorView* a, const TensorView* b) {
    if (a->dtype != b->dtype) return layout_rank(a->dtype) > layout_rank(b->dtype);
    return a->name < b->name;
  });
  return order;
}

std::string header_json(const std::vector<const TensorView*>& order, const Metadata& metadata) {
  std::string json = "{";
  if (!metadata.empty()) {
    json += "\"__metadata__\":{";
    bool first = true;
    for (const auto& [key, value] : metadata) {
      if (!first) json += ',';
      first = false;
      append_json_string(json, key);
      json += ':';
      append_json_string(json, value);
    }
    json += '}';
  }
  std::uint64_t offset = 0;
  for (const TensorView* t : order) {
    if (json.size() > 1) json += ',';
    append_json_string(json, t->name);
    json += ":{\"dtype\":\"";
    json += dtype_name(t->dtype);
    json += "\",\"shape\":[";
    for (std::size_t i = 0; i < t->shape.size(); ++i) {
      if (i > 0) json += ',';
      json += std::to_string(t->shape[i]);
    }
    json += "],\"data_offsets\":[";
    json += std::to_string(offset);
    json += ',';
    offset += t->bytes.size();
    json += std::to_string(offset);
    json += "]}";
  }
  json += '}';
  return json;
}

}  // namespace

base::Expected<std::vector<std::uint8_t>> serialize_safetensors(std::span<const TensorView> tensors, const Metadata& metadata) {
  using Result = base::Expected<std::vector<std::uint8_t>>;
  std::set<std::string_view> names;
  for (const auto& t : tensors) {
    const std::string who = tensor_label(t.name);
    if (t.name == "__metadata__") return Result::failure(who + ": the name is reserved for the metadata");
    if (!names.insert(t.name).second) return Result::failure(who + ": duplicate name");
    if (const auto problem = element_bytes_problem(t); !problem.empty()) return Result::failure(who + ": " + problem);
  }
  const auto order = layout_order(tensors);
  std::string header = header_json(order, metadata);
  // Our own strict reader checks what we wrote; in practice this catches a name or metadata
  // string that is not valid UTF-8, which no safetensors reader would accept.
  try {
    (void)cli::parse_json(header, "header");
  } catch (const cli::InputError& e) {
    return Result::failure(std::string("a tensor name or metadata string is not valid JSON text: ") + e.what());
  }
  header.append((8 - header.size() % 8) % 8, ' ');

  std::uint64_t data_size = 0;
  for (const auto& t : tensors) data_size += t.bytes.size();
  std::vector<std::uint8_t> out(8 + header.size());
  store_le<std::uint64_t>(header.size(), out.data());
  std::copy(header.begin(), header.end(), out.begin() + 8);
  out.reserve(out.size() + data_size);
  for (const TensorView* t : order) out.insert(out.end(), t->bytes.begin(), t->bytes.end());
  return Result::success(std::move(out));
}

base::Expected<std::uint64_t> write_safetensors(const std::string& path, std::span<const TensorView> tensors,
                                                const Metadata& metadata) {
  using Result = base::Expected<std::uint64_t>;
  auto bytes = serialize_safetensors(tensors, metadata);
  if (!bytes.ok()) return Result::failure(path + ": cannot write: " + bytes.error());
  const auto& data = bytes.value();

  // Through a temporary file beside the target (cli::AtomicOutput), so `path` is either the old
  // file or the complete new one, and a device given as the path is written, never replaced.
  try {
    cli::AtomicOutput out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    out.commit();
  } catch (const cli::InputError& e) {
    return Result::failure(e.what());
  }
  return Result::success(data.size());
}

}  // namespace erm::model_io
