#pragma once
// Errors as values: every calibration entry point that can meet bad input returns a Result,
// so host tools can report one clear line and nothing throws across the API. Shaped like
// erm::base::Result, but carries a message naming the bad field and value instead of a Status code,
// because its reader is a person at a command line, not a safe reaction on the tick path.

#include <string>
#include <utility>
#include <variant>

namespace erm::calibration {

struct Error {
  std::string message;
};

template <class T>
class Result {
 public:
  Result(T value) : state_(std::move(value)) {}  // NOLINT: implicit on purpose, `return value;`
  Result(Error error)
      : state_(std::move(error)) {}  // NOLINT: implicit on purpose, `return Error{...};`

  [[nodiscard]] bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  // Precondition: ok(). Reading the value of a failed Result is a programming error
  // (std::bad_variant_access), never a reaction to bad input.
  [[nodiscard]] const T& value() const { return std::get<T>(state_); }
  const T& operator*() const { return value(); }
  const T* operator->() const { return &value(); }

  // Precondition: !ok().
  [[nodiscard]] const std::string& error() const { return std::get<Error>(state_).message; }

 private:
  std::variant<T, Error> state_;
};

}  // namespace erm::calibration
