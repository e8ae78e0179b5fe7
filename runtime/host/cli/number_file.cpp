#include "runtime/host/cli/number_file.hpp"

#include <cmath>

#include <fstream>
#include <sstream>
#include <string_view>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::cli {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return "";
  return std::string(s.substr(first, s.find_last_not_of(" \t\r") - first + 1));
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string format_minimum(double minimum) {
  std::ostringstream out;
  out << minimum;
  return out.str();
}

// Lines in bounded pieces: std::getline would grow one string without end on a file with no
// newline (a binary file, a FIFO fed from /dev/zero).
class LineReader {
 public:
  LineReader(const std::string& path, std::uint64_t max_bytes) : path_(path), in_(path, std::ios::binary), max_bytes_(max_bytes) {
    if (!in_) throw InputError(path + ": cannot open file");
  }

  // The next line without its '\n'; false at the end of the file.
  bool next(std::string_view& line) {
    if (!in_) return false;
    in_.getline(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    const auto count = static_cast<std::size_t>(in_.gcount());
    bytes_ += count;
    ++number_;
    if (in_.bad()) throw InputError(path_ + ":" + std::to_string(number_) + ": read error");
    if (in_.fail() && !in_.eof()) {
      throw InputError(path_ + ":" + std::to_string(number_) + ": line longer than " +
                       std::to_string(kMaxNumberLineBytes) + " bytes (not a text file?)");
    }
    if (bytes_ > max_bytes_)
      throw InputError(path_ + ": over the limit of " + std::to_string(max_bytes_) + " bytes for a number file");
    if (in_.eof() && count == 0) return false;
    line = std::string_view(buffer_.data(), in_.eof() ? count : count - 1);  // gcount counts the '\n'
    return true;
  }
  std::size_t number() const { return number_; }

 private:
  const std::string& path_;
  std::ifstream in_;
  std::uint64_t max_bytes_;
  std::vector<char> buffer_ = std::vector<char>(kMaxNumberLineBytes + 1);
  std::uint64_t bytes_ = 0;
  std::size_t number_ = 0;
};

}  // namespace

std::vector<double> read_numbers(const std::string& path, const std::string& column, double minimum, double maximum) {
  check_input_file(path, kMaxNumberFileBytes, "a number file");
  LineReader reader(path, kMaxNumberFileBytes);
  std::vector<double> values;
  std::size_t column_index = 0;
  bool need_header = !column.empty();
  for (std::string_view line; reader.next(line);) {
    if (reader.number() == 1) line = without_bom(line);
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(reader.number()) + ": ";
    if (need_header) {
      const auto names = split_csv(text);
      std::size_t i = 0;
      while (i < names.size() && names[i] != column) ++i;
      if (i == names.size()) throw InputError(where + "no column " + quote(column) + " in the header");
      column_index = i;
      need_header = false;
      continue;
    }
    std::string cell = text;
    if (!column.empty()) {
      const auto cells = split_csv(text);
      if (column_index >= cells.size()) throw InputError(where + "no value in column " + quote(column));
      cell = cells[column_index];
    }
    const auto value = parse_double(cell);
    if (!value) throw InputError(where + "not a number: " + quote(cell));
    if (*value < minimum || *value > maximum) {
      const std::string range = std::isinf(maximum) ? ">= " + format_minimum(minimum)
                                                    : "in [" + format_minimum(minimum) + ", " + format_minimum(maximum) + "]";
      throw InputError(where + "must be " + range + ", got " + quote(cell));
    }
    if (values.size() == kMaxNumbers) throw InputError(path + ": more than " + std::to_string(kMaxNumbers) + " values");
    values.push_back(*value);
  }
  if (values.empty()) throw InputError(path + ": no values");
  return values;
}

}  // namespace erm::cli
