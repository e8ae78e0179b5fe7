#include "runtime/host/cli/input_file.hpp"

#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {

InputFile check_input_file(const std::string& path, std::uint64_t max_bytes, const char* kind) {
  InputFile info;
  if (auto problem = input_file_problem(path, max_bytes, kind, &info)) throw InputError(*problem);
  return info;
}

std::string read_file_text(const std::string& path, std::uint64_t max_bytes, const char* kind) {
  auto text = drivers::read_input_file(path, max_bytes, kind);
  if (!text.ok()) throw InputError(text.error());
  return std::move(text).take();
}

}  // namespace erm::cli
