#include "runtime/cli/tool_main.hpp"

#include <exception>
#include <iostream>

#include "runtime/cli/args.hpp"

namespace erm::cli {

int run_tool(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
}

}  // namespace erm::cli
