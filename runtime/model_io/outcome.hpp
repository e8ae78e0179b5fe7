#pragma once
// A value, or the one-line message saying why there is none ("file: tensor 'x': field: ...").
// The safetensors reader and writer return it instead of throwing, so a caller can report or
// recover; value() on a failure throws cli::InputError with the message, so a host tool that
// just wants the value writes read_safetensors(path).value() and cli::run_tool prints the line.

#include <optional>
#include <string>
#include <utility>

#include "runtime/cli/number_file.hpp"  // InputError

namespace erm::model_io {

template <class T>
class Outcome {
 public:
  static Outcome success(T value) {
    Outcome o;
    o.value_.emplace(std::move(value));
    return o;
  }
  static Outcome failure(std::string message) {
    Outcome o;
    o.error_ = std::move(message);
    return o;
  }

  [[nodiscard]] bool ok() const noexcept { return value_.has_value(); }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }  // empty when ok

  const T& value() const& {
    if (!value_) throw cli::InputError(error_);
    return *value_;
  }
  T value() && {
    if (!value_) throw cli::InputError(error_);
    return std::move(*value_);
  }

 private:
  Outcome() = default;
  std::optional<T> value_;
  std::string error_;
};

}  // namespace erm::model_io
