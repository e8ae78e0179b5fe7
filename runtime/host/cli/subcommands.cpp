#include "runtime/host/cli/subcommands.hpp"

#include <cstring>
#include <iostream>

#include "runtime/host/cli/tool_main.hpp"

namespace erm::cli {
namespace {

void print_usage(std::ostream& out, const std::string& program, const std::string& description,
                 std::span<const Subcommand> commands) {
  out << "usage: " << program << " <command> [options]   (" << program << " <command> --help for its options)\n\n"
      << description << "\n\ncommands:\n";
  for (const auto& c : commands) {
    const std::size_t width = std::strlen(c.name);
    out << "  " << c.name << std::string(width < 15 ? 15 - width : 1, ' ') << c.summary << "\n";
  }
}

}  // namespace

int run_subcommands(const std::string& program, const std::string& description,
                    std::span<const Subcommand> commands, int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? std::cerr : std::cout, program, description, commands);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : commands) {
    if (std::strcmp(argv[1], c.name) == 0) {
      return run_tool(program + " " + c.name, [&] { return c.run(argc, argv); });
    }
  }
  std::cerr << program << ": unknown command '" << argv[1] << "' (see " << program << " --help)\n";
  return 2;
}

}  // namespace erm::cli
