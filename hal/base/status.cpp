#include "hal/base/status.hpp"

namespace erm::base {

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_argument: return "invalid_argument";
    case Status::not_finite: return "not_finite";
    case Status::not_ready: return "not_ready";
    case Status::capacity_exceeded: return "capacity_exceeded";
    case Status::empty: return "empty";
    case Status::size_mismatch: return "size_mismatch";
    case Status::jittered: return "jittered";
    case Status::timeout: return "timeout";
    case Status::io_error: return "io_error";
  }
  return "unknown";
}

}  // namespace erm::base
