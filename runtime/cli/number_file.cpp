#include "runtime/cli/number_file.hpp"

#include <fstream>
#include <sstream>

#include "runtime/cli/args.hpp"

namespace erm::cli {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

std::vector<double> read_numbers(const std::string& path, const std::string& column) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  std::vector<double> values;
  std::string line;
  std::size_t line_number = 0;
  std::size_t column_index = 0;
  bool need_header = !column.empty();
  while (std::getline(in, line)) {
    ++line_number;
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (need_header) {
      const auto names = split_csv(text);
      std::size_t i = 0;
      while (i < names.size() && names[i] != column) ++i;
      if (i == names.size()) throw InputError(where + "no column '" + column + "' in the header");
      column_index = i;
      need_header = false;
      continue;
    }
    std::string cell = text;
    if (!column.empty()) {
      const auto cells = split_csv(text);
      if (column_index >= cells.size()) throw InputError(where + "no value in column '" + column + "'");
      cell = cells[column_index];
    }
    const auto value = parse_double(cell);
    if (!value) throw InputError(where + "not a number: '" + cell + "'");
    values.push_back(*value);
  }
  if (values.empty()) throw InputError(path + ": no values");
  return values;
}

std::ofstream open_output(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  return out;
}

}  // namespace erm::cli
