#pragma once
// Command-line options for the host tools: declared once, parsed, validated, and turned into
// `--help` text. Bad input throws UsageError with one line naming the option and the value;
// each tool's main prints it and exits with status 2.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace erm::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(std::string program, std::string summary);

  // --name VALUE, optional unless required; `fallback` is shown in --help and returned by get().
  Args& option(const std::string& name, const std::string& metavar, const std::string& help,
               std::optional<std::string> fallback = std::nullopt);
  Args& required(const std::string& name, const std::string& metavar, const std::string& help);
  Args& flag(const std::string& name, const std::string& help);  // --name, no value
  // An option that may be given more than once (get_all() has every value, in order). Any other
  // option given twice is a UsageError: silently keeping one of them would lose the other.
  Args& repeatable(const std::string& name);

  // Parses argv[first..argc). Returns false when --help was asked for (usage already printed).
  bool parse(int argc, const char* const* argv, int first = 1);

  bool has(const std::string& name) const;                          // given on the command line (or has a fallback)
  bool given(const std::string& name) const;                        // given on the command line
  std::string get(const std::string& name) const;                   // the last value given
  std::vector<std::string> get_all(const std::string& name) const;  // every value given, in order
  double get_double(const std::string& name) const;
  long get_int(const std::string& name, long min, long max) const;

  std::string usage() const;
  const std::string& program() const { return program_; }

 private:
  struct Spec {
    std::string metavar;  // empty for flags
    std::string help;
    std::optional<std::string> fallback;
    bool required = false;
    bool repeatable = false;
  };
  const Spec& spec(const std::string& name) const;

  std::string program_;
  std::string summary_;
  std::vector<std::string> order_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
};

// Strict number parsing (whole string, finite): nullopt if `text` is not a number.
std::optional<double> parse_double(const std::string& text);

// The non-empty items of a `separator`-separated option value ("bo,random,,none" -> 3 items).
std::vector<std::string> split_list(const std::string& text, char separator = ',');

}  // namespace erm::cli
