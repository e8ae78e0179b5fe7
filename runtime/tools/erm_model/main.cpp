#include <cstring>
#include <iostream>
#include <string>

#include "runtime/cli/tool_main.hpp"
#include "runtime/tools/erm_model/commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, const char* const*);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"calibrate", erm::tools::calibrate_command, "fit nominal errors, print the threshold ULe"},
    {"detect", erm::tools::detect_command, "run the emergency detector over an error series"},
    {"sample", erm::tools::sample_command, "draw synthetic errors from a distribution"},
};

void print_usage(std::ostream& out) {
  out << "usage: erm-model <command> [options]   (erm-model <command> --help for its options)\n\n"
         "Prepares what the firmware loads: detection thresholds now; models as they arrive.\n\n"
         "commands:\n";
  for (const auto& c : kCommands) out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) {
      return erm::cli::run_tool(std::string("erm-model ") + c.name, [&] { return c.run(argc, argv); });
    }
  }
  std::cerr << "erm-model: unknown command '" << argv[1] << "' (see erm-model --help)\n";
  return 2;
}
