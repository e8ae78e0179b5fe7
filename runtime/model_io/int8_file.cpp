#include "runtime/model_io/int8_file.hpp"

#include <span>

#include "algorithms/int8/model_blob.hpp"
#include "drivers/file/input_file.hpp"

namespace erm::model_io {
namespace {

// The VAE's blob is about 4.4 MB; anything far larger is not one, and is not read into memory.
constexpr std::uint64_t kMaxInt8ModelBytes = 64ull << 20;

}  // namespace

bool is_int8_model_path(const std::string& path) noexcept {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".ermq") == 0;
}

base::Expected<int8::Int8Model> read_int8_model(const std::string& path) {
  using Result = base::Expected<int8::Int8Model>;
  const auto bytes = drivers::read_input_file(path, kMaxInt8ModelBytes, "an int8 model");
  if (!bytes.ok()) return Result::failure(bytes.error());
  const std::string& text = bytes.value();
  auto parsed = int8::parse_model(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  if (!parsed.ok()) return Result::failure(path + ": " + parsed.error());
  return parsed;
}

}  // namespace erm::model_io
