#pragma once
// Reads a series of numbers: one per line, or one named column of a CSV file with a header.
// Blank lines and lines starting with '#' are skipped, and so is a UTF-8 byte-order mark at the
// start. Anything else that is not a number is an InputError naming the file and line, e.g.
// "errors.txt:17: not a number: 'abc'" (the value escaped and cut, see message_text.hpp).
// The file is checked first (input_file.hpp): a directory or a device is refused, and a file
// over kMaxNumberFileBytes, a line over kMaxNumberLineBytes or more than kMaxNumbers values is
// an error rather than a read until memory runs out.

#include <cstddef>
#include <fstream>  // kept: includers have long had it from here
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace erm::cli {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxNumbers = 100'000'000;
inline constexpr std::size_t kMaxNumberLineBytes = 1 << 16;

// `column` empty: the whole line is the value. Otherwise the file is CSV and the first
// non-comment line is its header. Values outside [minimum, maximum] are refused by line
// ("must be in [0, 12288]"). Throws InputError for a missing or unreadable file, a missing
// column, a bad value, or no values at all.
std::vector<double> read_numbers(const std::string& path, const std::string& column = "",
                                 double minimum = -std::numeric_limits<double>::infinity(),
                                 double maximum = std::numeric_limits<double>::infinity());

}  // namespace erm::cli
