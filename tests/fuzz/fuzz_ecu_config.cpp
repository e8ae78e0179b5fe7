// libFuzzer target for erm-ecu's configuration parser (runtime/ecu/ecu_config.hpp): the file
// given with --config and the --set lists are outside data the firmware reads at start-up,
// through the parameter table (numbers, flags, choices, the responder registry's names and
// patterns such as hold:A1:A2). Whatever the text, apply_config_text, apply_assignments and
// validate must not crash, read out of bounds, hit undefined behaviour or leak; the firmware is
// built without exceptions, so none may escape either. Every problem is one line, prefixed by
// its source ("fuzz.conf:LINE: ..." or "--set: ..."), as the header promises. A configuration
// that was accepted reads back from to_config_text() to the same configuration (same text
// again, same validate() verdict), and describe_parameters() copes with it.
//
// The input: the config file's text up to the first NUL byte; after it, a --set list (both
// applied to one EcuConfig, the file first, each with its own set of seen names as erm-ecu
// does: a --set may override a file's value, not another --set's).
//
// The read-back is checked only when model.path can be written as a file line: a --set value
// may hold '#' or a newline, which a `name = value` line cannot (to_config_text writes it as
// it is; nothing in the project feeds such a path back).
// Seeds (corpus_ecu_config/): runtime/ecu/erm-ecu.conf, pieces of it, --set lists, and lines
// that reach each kind of error.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "runtime/ecu/ecu_config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm;

bool one_line(const std::string& problem) { return problem.find('\n') == std::string::npos; }

bool starts_with(const std::string& s, std::string_view prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

void check_problem(const std::string& problem, std::string_view prefix) {
  if (problem.empty()) return;
  if (!one_line(problem)) erm::fuzz::fail("a problem that is not one line", problem);
  if (!starts_with(problem, prefix)) erm::fuzz::fail("a problem that does not name its source", problem);
}

bool writable_as_line(const std::string& value) {
  if (value.find_first_of("#\n") != std::string::npos) return false;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  return value.empty() || (!blank(value.front()) && !blank(value.back()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto nul = input.find('\0');
  const std::string_view text = input.substr(0, nul);
  const std::string_view list = nul == std::string_view::npos ? std::string_view{} : input.substr(nul + 1);

  ecu::EcuConfig config;
  ecu::SeenNames file_names, set_names;
  std::string problem = ecu::apply_config_text(config, text, "fuzz.conf", &file_names);
  check_problem(problem, "fuzz.conf:");
  if (problem.empty() && nul != std::string_view::npos) {
    problem = ecu::apply_assignments(config, list, "--set", &set_names);
    check_problem(problem, "--set");
  }
  const std::string verdict = ecu::validate(config);
  if (!one_line(verdict)) erm::fuzz::fail("validate: a problem that is not one line", verdict);
  (void)ecu::describe_parameters(config);
  if (!problem.empty() || !writable_as_line(config.model_path)) return 0;

  // Accepted: the printed configuration reads back to the same configuration.
  const std::string printed = ecu::to_config_text(config);
  ecu::EcuConfig again;
  const std::string reread = ecu::apply_config_text(again, printed, "printed");
  if (!reread.empty()) erm::fuzz::fail("to_config_text's output does not read back", reread);
  if (ecu::to_config_text(again) != printed) erm::fuzz::fail("to_config_text's output reads back to another config", printed);
  if (ecu::validate(again) != verdict) erm::fuzz::fail("the read-back config validates differently", verdict);
  return 0;
}
