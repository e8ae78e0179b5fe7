#pragma once
// The one way a host tool turns failure into output: a single line on stderr, prefixed with
// the tool's name, and an exit status (2 for usage errors, 1 for everything else). The message is
// escaped and cut (message_text.hpp one_line), so it is one line whatever it holds.

#include <functional>
#include <string>

namespace erm::cli {

int run_tool(const std::string& program, const std::function<int()>& body);

}  // namespace erm::cli
