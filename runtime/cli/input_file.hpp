#pragma once
// Input files of the host tools, checked before they are read: a regular file no larger than
// the kind's cap, or a FIFO (a shell pipe, <(...)), whose reading stops at the cap. A
// directory, a device such as /dev/zero, or a socket is refused by name, so no tool reads an
// endless input until memory runs out or takes a directory for an empty file.
//
// Errors are one line naming the file: "cfg: is a directory", "/dev/zero: not a regular file",
// "big.json: 20000000 bytes, over the limit of 16777216 for a JSON file".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace erm::cli {

// The caps, by kind; datasets and models are checked against their own layouts as well.
inline constexpr std::uint64_t kMaxJsonFileBytes = 16ull << 20;     // scenarios, thresholds, cards
inline constexpr std::uint64_t kMaxConfigFileBytes = 1ull << 20;    // erm-ecu's name = value file
inline constexpr std::uint64_t kMaxNumberFileBytes = 2ull << 30;    // error logs: 10^8 values
inline constexpr std::uint64_t kMaxPngFileBytes = 64ull << 20;
inline constexpr std::uint64_t kMaxModelFileBytes = 1ull << 30;     // the VAE is 17 MB, a checkpoint 52
inline constexpr std::uint64_t kMaxDatasetFileBytes = 16ull << 30;  // 72,000 frames are 886 MB

struct InputFile {
  bool regular = true;       // false: a FIFO, its size unknown until read
  std::uint64_t size = 0;    // bytes, for a regular file
};

// The problem with `path` as an input of at most `max_bytes` ("PATH: problem"), or nullopt;
// `kind` names the cap in the message ("a JSON file"). Fills `info` when there is none.
std::optional<std::string> input_file_problem(const std::string& path, std::uint64_t max_bytes,
                                              const char* kind = "an input file", InputFile* info = nullptr);

// The same, throwing InputError; returns what it found.
InputFile check_input_file(const std::string& path, std::uint64_t max_bytes, const char* kind = "an input file");

// The whole file, at most `max_bytes` (a FIFO is refused when it reaches the cap).
std::string read_file_text(const std::string& path, std::uint64_t max_bytes, const char* kind = "an input file");

// A leading UTF-8 byte-order mark, which some editors write, removed (the text otherwise kept).
std::string_view without_bom(std::string_view text);

}  // namespace erm::cli
