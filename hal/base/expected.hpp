#pragma once
// A value, or the one-line message saying why there is none ("file: tensor 'x': field: ...").
// The project's one value-or-message type, for start-up and host code that reads files and
// must say which file, field and value is wrong (the tick path uses base::Result, whose
// reason is a Status code). It never throws: a host tool that just wants the value turns a
// failure into its error line with cli::value_or_throw (runtime/host/cli/tool_main.hpp).

#include <optional>
#include <string>
#include <utility>

namespace erm::base {

template <class T>
class Expected {
 public:
  Expected(T value) : value_(std::move(value)) {}                          // NOLINT: implicit by design, as base::Result
  static Expected success(T value) { return Expected(std::move(value)); }  // NOLINT(performance-unnecessary-value-param): moved
  static Expected failure(std::string message) {
    Expected e;
    e.error_ = std::move(message);
    return e;
  }

  [[nodiscard]] bool ok() const noexcept { return value_.has_value(); }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }  // empty when ok

  // Precondition: ok().
  [[nodiscard]] const T& value() const& noexcept { return *value_; }
  [[nodiscard]] T take() && noexcept { return std::move(*value_); }

 private:
  Expected() = default;
  std::optional<T> value_;
  std::string error_;
};

}  // namespace erm::base
