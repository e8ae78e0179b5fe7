#pragma once
// The one way a host tool turns failure into output: a single line on stderr, prefixed with
// the tool's name, and an exit status (2 for usage errors, 1 for everything else). The message is
// escaped and cut (message_text.hpp one_line), so it is one line whatever it holds.

#include <functional>
#include <string>

#include "hal/base/expected.hpp"
#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {

int run_tool(const std::string& program, const std::function<int()>& body);

// The value, or the failure's message thrown as InputError for run_tool to print.
template <class T>
T value_or_throw(base::Expected<T>&& expected) {
  if (!expected.ok()) throw InputError(expected.error());
  return std::move(expected).take();
}
template <class T>
const T& value_or_throw(const base::Expected<T>& expected) {
  if (!expected.ok()) throw InputError(expected.error());
  return expected.value();
}

}  // namespace erm::cli
