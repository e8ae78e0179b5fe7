#include "drivers/file/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace erm::drivers {
namespace {

std::string over_limit(const std::string& path, std::uint64_t size, std::uint64_t max_bytes, const char* kind) {
  return path + ": " + std::to_string(size) + " bytes, over the limit of " + std::to_string(max_bytes) + " for " + kind;
}

}  // namespace

std::optional<std::string> input_file_problem(const std::string& path, std::uint64_t max_bytes, const char* kind,
                                              InputFile* info) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path + ": cannot open file: " + std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return path + ": is a directory, not a file";
  InputFile found;
  if (S_ISFIFO(st.st_mode)) {
    found.regular = false;
  } else if (!S_ISREG(st.st_mode)) {
    return path + ": not a regular file";
  } else {
    found.size = static_cast<std::uint64_t>(st.st_size);
    if (found.size > max_bytes) return over_limit(path, found.size, max_bytes, kind);
  }
  if (info) *info = found;
  return std::nullopt;
}

base::Expected<std::string> read_input_file(const std::string& path, std::uint64_t max_bytes, const char* kind) {
  using Result = base::Expected<std::string>;
  InputFile info;
  if (auto problem = input_file_problem(path, max_bytes, kind, &info)) return Result::failure(*problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result::failure(path + ": cannot open file");
  std::string text;
  text.reserve(static_cast<std::size_t>(info.size));
  // Read straight into the string, 64 KiB at a time (a buffer that size would not fit the
  // firmware's stack-frame bound).
  constexpr std::size_t kChunkBytes = 1 << 16;
  while (in) {
    const std::size_t before = text.size();
    text.resize(before + kChunkBytes);
    in.read(text.data() + before, static_cast<std::streamsize>(kChunkBytes));
    text.resize(before + static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) return Result::failure(over_limit(path, text.size(), max_bytes, kind) + " (read so far)");
  }
  if (in.bad()) return Result::failure(path + ": read error");
  return text;
}

std::string_view without_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

}  // namespace erm::drivers
