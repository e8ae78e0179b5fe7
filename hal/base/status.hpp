#pragma once
// Status codes and a small result type for the tick path: errors are values, never exceptions.
// Every status has a defined safe reaction at the call site; the names say what went wrong.

#include <cstdint>
#include <utility>

namespace erm::base {

enum class Status : std::uint8_t {
  ok,
  invalid_argument,   // a parameter or input outside its documented domain
  not_finite,         // NaN or Inf where a finite number is required
  not_ready,          // not enough data yet (e.g. detector window not full)
  capacity_exceeded,  // a fixed-capacity store is full
  empty,              // nothing to read
  size_mismatch,      // two inputs that must have the same size do not
  jittered,           // a numerical safeguard was applied (e.g. Cholesky pivot raised); result valid
  timeout,            // an input is older than its allowed age
  io_error,           // a port or driver reported a failure
};

// Stable, lower-case name for logs and JSON (never null).
const char* to_string(Status status) noexcept;

// True for statuses whose result may be used (ok and informational ones).
constexpr bool usable(Status status) noexcept {
  return status == Status::ok || status == Status::jittered;
}

// A value or the reason there is none. T must be default-constructible; the value of a failed
// Result is T{} and must not be used. Kept deliberately smaller than std::expected.
template <class T>
class Result {
 public:
  constexpr Result(T value) noexcept : value_(std::move(value)) {}  // NOLINT: implicit by design
  constexpr Result(Status status) noexcept : status_(status) {}     // NOLINT: implicit by design

  [[nodiscard]] constexpr bool ok() const noexcept { return usable(status_); }
  [[nodiscard]] constexpr Status status() const noexcept { return status_; }
  [[nodiscard]] constexpr const T& value() const noexcept { return value_; }
  [[nodiscard]] constexpr T value_or(T fallback) const noexcept { return ok() ? value_ : fallback; }

 private:
  T value_{};
  Status status_ = Status::ok;
};

}  // namespace erm::base
