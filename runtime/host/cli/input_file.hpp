#pragma once
// Input files of the host tools: the caps by kind, and drivers/file's checked reading with
// its one-line errors thrown as InputError (cli::run_tool prints them).

#include <cstdint>
#include <string>

#include "drivers/file/input_file.hpp"

namespace erm::cli {

// The caps, by kind; datasets and models are checked against their own layouts as well.
inline constexpr std::uint64_t kMaxJsonFileBytes = 16ull << 20;   // scenarios, thresholds, cards
inline constexpr std::uint64_t kMaxNumberFileBytes = 2ull << 30;  // error logs: 10^8 values
inline constexpr std::uint64_t kMaxPngFileBytes = 64ull << 20;
inline constexpr std::uint64_t kMaxModelFileBytes = 1ull << 30;     // the VAE is 17 MB, a checkpoint 52
inline constexpr std::uint64_t kMaxDatasetFileBytes = 16ull << 30;  // 72,000 frames are 886 MB

using drivers::input_file_problem;
using drivers::InputFile;
using drivers::without_bom;

// drivers::input_file_problem, throwing InputError; returns what it found.
InputFile check_input_file(const std::string& path, std::uint64_t max_bytes, const char* kind = "an input file");

// The whole file, at most `max_bytes` (a FIFO is refused when it reaches the cap); throws InputError.
std::string read_file_text(const std::string& path, std::uint64_t max_bytes, const char* kind = "an input file");

}  // namespace erm::cli
