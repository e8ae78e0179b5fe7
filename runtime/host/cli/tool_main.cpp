#include "runtime/host/cli/tool_main.hpp"

#include <exception>
#include <iostream>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::cli {

// Messages are built from file names and values; every '...'-quoted value is cut to 80
// characters and the whole kept to one line, however odd the text (a newline in a value, a
// megabyte-long one that no caller cut).
int run_tool(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << one_line(cut_quoted(e.what())) << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << one_line(cut_quoted(e.what())) << '\n';
    return 1;
  }
}

}  // namespace erm::cli
