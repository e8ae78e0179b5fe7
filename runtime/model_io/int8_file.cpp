#include "runtime/model_io/int8_file.hpp"

#include <fstream>
#include <iterator>
#include <vector>

#include "algorithms/int8/model_blob.hpp"
#include "runtime/cli/atomic_output.hpp"
#include "runtime/cli/input_file.hpp"

namespace erm::model_io {
namespace {

// The VAE's blob is about 4.4 MB; anything far larger is not one, and is not read into memory.
constexpr std::uint64_t kMaxInt8ModelBytes = 64ull << 20;

}  // namespace

bool is_int8_model_path(const std::string& path) noexcept {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".ermq") == 0;
}

Outcome<int8::Int8Model> read_int8_model(const std::string& path) {
  using Result = Outcome<int8::Int8Model>;
  cli::InputFile info;
  if (auto problem = cli::input_file_problem(path, kMaxInt8ModelBytes, "an int8 model", &info)) return Result::failure(*problem);
  if (!info.regular) return Result::failure(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result::failure(path + ": cannot open");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad() || bytes.size() != info.size) return Result::failure(path + ": read error");
  auto parsed = int8::parse_model(bytes);
  if (!parsed.ok()) return Result::failure(path + ": " + parsed.error());
  return Result::success(std::move(parsed).take());
}

Outcome<std::uint64_t> write_int8_model(const std::string& path, const int8::Int8Model& model) {
  if (const std::string problem = int8::validate_model(model); !problem.empty())
    return Outcome<std::uint64_t>::failure(path + ": refusing to write a model the loader would refuse: " + problem);
  const std::vector<std::uint8_t> bytes = int8::serialize_model(model);
  try {
    cli::AtomicOutput out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.commit();
  } catch (const cli::InputError& e) {
    return Outcome<std::uint64_t>::failure(e.what());
  }
  return Outcome<std::uint64_t>::success(bytes.size());
}

}  // namespace erm::model_io
