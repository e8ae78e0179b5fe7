#pragma once
// What the libFuzzer targets in tests/fuzz share: a reader that takes fields from the input
// (little-endian; past the end it yields zeros, so every input is some record), a file holding
// the input for the parsers that read a path, and the way a target reports a broken property
// (one line on stderr, then abort(): libFuzzer keeps the input as a crash-* artifact).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

namespace erm::fuzz {

// A broken property: the target's finding. Never returns.
[[noreturn]] inline void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz property broken: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

#define ERM_FUZZ_CHECK(condition) \
  ((condition) ? static_cast<void>(0) : ::erm::fuzz::fail(#condition " (" __FILE__ ":" ERM_FUZZ_STR(__LINE__) ")"))
#define ERM_FUZZ_STR(x) ERM_FUZZ_STR2(x)
#define ERM_FUZZ_STR2(x) #x

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }
  const std::uint8_t* data() const noexcept { return data_; }

  std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(take(1)); }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(take(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(take(4)); }
  std::uint64_t u64() noexcept { return take(8); }
  double f64() noexcept {
    const std::uint64_t bits = u64();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  // Up to n bytes into out (the rest of out zero); returns how many there were.
  std::size_t copy(std::uint8_t* out, std::size_t n) noexcept {
    const std::size_t k = n < size_ ? n : size_;
    if (k != 0) std::memcpy(out, data_, k);
    if (n > k) std::memset(out + k, 0, n - k);
    data_ += k;
    size_ -= k;
    return k;
  }
  std::string_view rest() noexcept {
    const std::string_view s(reinterpret_cast<const char*>(data_), size_);
    data_ += size_;
    size_ = 0;
    return s;
  }

 private:
  std::uint64_t take(std::size_t n) noexcept {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n && size_ != 0; ++i, ++data_, --size_) v |= std::uint64_t{*data_} << (8 * i);
    return v;
  }

  const std::uint8_t* data_;
  std::size_t size_;
};

// The directory for per-run files: /dev/shm (memory, no disk wear) when there is one, else
// $TMPDIR or /tmp.
inline std::string scratch_dir() {
  if (::access("/dev/shm", W_OK) == 0) return "/dev/shm";
  const char* tmp = std::getenv("TMPDIR");
  return tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
}

// The input as a file for one run: a name of this process's own ("erm-fuzz-<pid>-<tag><suffix>"),
// written whole, removed by the destructor (also when the parser throws).
class ScratchFile {
 public:
  ScratchFile(std::string_view tag, std::string_view suffix, const void* data, std::size_t size)
      : path_(scratch_dir() + "/erm-fuzz-" + std::to_string(::getpid()) + "-" + std::string(tag) + std::string(suffix)) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr) fail("cannot create the scratch file", path_);
    const bool ok = (size == 0 || std::fwrite(data, 1, size, f) == size);
    if (std::fclose(f) != 0 || !ok) fail("cannot write the scratch file", path_);
  }
  ~ScratchFile() { std::remove(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

}  // namespace erm::fuzz
