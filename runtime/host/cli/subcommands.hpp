#pragma once
// `tool <command> [options]`: the dispatch every multi-command host tool shares (erm-model,
// erm-bench). `tool --help` lists the commands; each command parses its own options.

#include <span>
#include <string>

namespace erm::cli {

struct Subcommand {
  const char* name;
  int (*run)(int argc, const char* const* argv);  // gets the whole argv; its options start at argv[2]
  const char* summary;
};

// Runs the command named by argv[1] through run_tool (one-line errors, exit 1 or 2).
// `description` is printed under the usage line of --help.
int run_subcommands(const std::string& program, const std::string& description,
                    std::span<const Subcommand> commands, int argc, char** argv);

}  // namespace erm::cli
