#include "runtime/model_io/int8_file.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "algorithms/int8/model_blob.hpp"

namespace erm::model_io {

bool is_int8_model_path(const std::string& path) noexcept {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".ermq") == 0;
}

Outcome<int8::Int8Model> read_int8_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Outcome<int8::Int8Model>::failure(path + ": cannot open");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto parsed = int8::parse_model(bytes);
  if (!parsed.ok()) return Outcome<int8::Int8Model>::failure(path + ": " + parsed.error());
  return Outcome<int8::Int8Model>::success(std::move(parsed).take());
}

Outcome<std::uint64_t> write_int8_model(const std::string& path, const int8::Int8Model& model) {
  if (const std::string problem = int8::validate_model(model); !problem.empty())
    return Outcome<std::uint64_t>::failure(path + ": refusing to write a model the loader would refuse: " + problem);
  const std::vector<std::uint8_t> bytes = int8::serialize_model(model);
  const std::string temp = path + ".partial";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return Outcome<std::uint64_t>::failure(path + ": cannot create " + temp);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) return Outcome<std::uint64_t>::failure(path + ": write error (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) return Outcome<std::uint64_t>::failure(path + ": cannot rename " + temp + " into place: " + ec.message());
  return Outcome<std::uint64_t>::success(bytes.size());
}

}  // namespace erm::model_io
