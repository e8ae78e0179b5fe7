#pragma once
// Reads a series of numbers: one per line, or one named column of a CSV file with a header.
// Blank lines and lines starting with '#' are skipped. Anything else that is not a number is an
// InputError naming the file and line, e.g. "errors.txt:17: not a number: 'abc'".

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace erm::cli {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `column` empty: the whole line is the value. Otherwise the file is CSV and the first
// non-comment line is its header. Throws InputError for a missing file, a missing column, a bad
// value, or no values at all.
std::vector<double> read_numbers(const std::string& path, const std::string& column = "");

// An output file for a tool's report; throws InputError "PATH: cannot write" if it cannot open.
std::ofstream open_output(const std::string& path);

}  // namespace erm::cli
