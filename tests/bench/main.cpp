// erm-bench: every timing benchmark of the project behind one executable. Timing lives here,
// never in pass/fail tests: these machines are shared and noisy.

#include <cstring>
#include <iostream>
#include <string>

#include "runtime/cli/tool_main.hpp"
#include "tests/bench/commands.hpp"

namespace {

struct Bench {
  const char* name;
  int (*run)(int, const char* const*);
  const char* summary;
};

constexpr Bench kBenches[] = {
    {"detect", erm::bench::detect_bench, "emergency-detector step (target: median <= 1 us)"},
    {"bo", erm::bench::bo_bench, "GP-UCB responder step at n = 0..29 (target at n = 29: median <= 20 us)"},
};

void print_usage(std::ostream& out) {
  out << "usage: erm-bench <benchmark> [--json] [options]   (erm-bench <benchmark> --help)\n\n"
         "Repeated timed runs after warm-up; prints median, p99 and max.\n\nbenchmarks:\n";
  for (const auto& b : kBenches) out << "  " << b.name << std::string(10 - std::strlen(b.name), ' ') << b.summary << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& b : kBenches) {
    if (std::strcmp(argv[1], b.name) == 0) {
      return erm::cli::run_tool(std::string("erm-bench ") + b.name, [&] { return b.run(argc, argv); });
    }
  }
  std::cerr << "erm-bench: unknown benchmark '" << argv[1] << "' (see erm-bench --help)\n";
  return 2;
}
