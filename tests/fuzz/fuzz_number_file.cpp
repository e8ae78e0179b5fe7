// libFuzzer target for the number-file reader (runtime/host/cli/number_file.hpp, read_numbers):
// error logs and e_t series the host tools read (erm-model calibrate, detect, ...). Whatever the
// file, it returns values or throws cli::InputError -- one line naming the file -- and nothing
// else happens: no other exception, crash, sanitizer report or leak. Beyond that the target keeps
// a model of the documented format beside the real reader and compares them: one value per line
// or one named CSV column under a header, blank and '#' lines skipped, a byte-order mark at the
// start skipped, values parsed as the tools' numbers (cli::parse_double) and kept in [minimum,
// maximum]. Both must accept the same files with bitwise the same values, and a refusal must name
// the line the model refuses ("PATH:LINE: ...") or, for a file-level problem, no line at all.
//
// The input: byte 0 picks the column (bits 0..1: whole line, "e_t", "x", whole line) and the
// range (bit 2: [0, 12288], else unbounded); the rest is the file, written to a scratch file per
// run (removed after it).
// Seeds (corpus_number_file/): e_t series as the tools write them, CSV files with and without
// the column, comments, CRLF, a BOM, and a line for each refusal.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return "";
  return std::string(s.substr(first, s.find_last_not_of(" \t\r") - first + 1));
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t from = 0;
  for (;;) {
    const auto comma = line.find(',', from);
    cells.push_back(trim(std::string_view(line).substr(from, comma == std::string::npos ? std::string::npos : comma - from)));
    if (comma == std::string::npos) return cells;
    from = comma + 1;
  }
}

// The documented format. Values, or the line of the first problem (0: a problem of the file).
struct ModelResult {
  std::vector<double> values;
  std::size_t error_line = 0;
  bool ok = false;
};

ModelResult model(std::string_view text, const std::string& column, double minimum, double maximum) {
  ModelResult r;
  bool need_header = !column.empty();
  std::size_t index = 0;
  std::size_t number = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    if (++number == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fail = [&] {
      r.error_line = number;
      return r;
    };
    if (need_header) {
      const auto names = split_csv(t);
      index = 0;
      while (index < names.size() && names[index] != column) ++index;
      if (index == names.size()) return fail();
      need_header = false;
      continue;
    }
    std::string cell = t;
    if (!column.empty()) {
      const auto cells = split_csv(t);
      if (index >= cells.size()) return fail();
      cell = cells[index];
    }
    const auto v = erm::cli::parse_double(cell);
    if (!v || *v < minimum || *v > maximum) return fail();
    r.values.push_back(*v);
  }
  r.ok = !r.values.empty();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kColumns[] = {"", "e_t", "x", ""};
  const std::string column = kColumns[data[0] & 3];
  const bool bounded = (data[0] & 4) != 0;
  const double minimum = bounded ? 0.0 : -std::numeric_limits<double>::infinity();
  const double maximum = bounded ? 12288.0 : std::numeric_limits<double>::infinity();
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  const erm::fuzz::ScratchFile file("numbers", ".txt", text.data(), text.size());
  const ModelResult expected = model(text, column, minimum, maximum);

  std::vector<double> values;
  try {
    values = erm::cli::read_numbers(file.path(), column, minimum, maximum);
  } catch (const erm::cli::InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') != std::string::npos) erm::fuzz::fail("an InputError that is not one line", what);
    if (expected.ok) erm::fuzz::fail("read_numbers refuses a file the format allows", what);
    const std::string line_prefix = file.path() + ":" + std::to_string(expected.error_line) + ": ";
    const std::string file_prefix = file.path() + ": ";
    if (expected.error_line != 0 ? what.compare(0, line_prefix.size(), line_prefix) != 0
                                 : what.compare(0, file_prefix.size(), file_prefix) != 0)
      erm::fuzz::fail("the refusal names another line than the format's first problem",
                      what + " (expected line " + std::to_string(expected.error_line) + ")");
    return 0;
  }
  if (!expected.ok) erm::fuzz::fail("read_numbers accepts a file the format refuses", "line " + std::to_string(expected.error_line));
  ERM_FUZZ_CHECK(values.size() == expected.values.size());
  ERM_FUZZ_CHECK(std::memcmp(values.data(), expected.values.data(), values.size() * sizeof(double)) == 0);
  for (const double v : values) ERM_FUZZ_CHECK(std::isfinite(v) && v >= minimum && v <= maximum);
  return 0;
}
