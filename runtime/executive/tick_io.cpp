#include "runtime/executive/tick_io.hpp"

namespace erm::executive {

const char* to_string(TickFlag flag) noexcept {
  switch (flag) {
    case TickFlag::frame_stale: return "frame_stale";
    case TickFlag::frame_repeated: return "frame_repeated";
    case TickFlag::policy_stale: return "policy_stale";
    case TickFlag::policy_not_finite: return "policy_not_finite";
    case TickFlag::observation_fault: return "observation_fault";
    case TickFlag::responder_fault: return "responder_fault";
    case TickFlag::manual_trigger: return "manual_trigger";
    case TickFlag::detector_ready: return "detector_ready";
    case TickFlag::detector_fired: return "detector_fired";
    case TickFlag::vehicle_stale: return "vehicle_stale";
    case TickFlag::detector_armed: return "detector_armed";
    case TickFlag::bus_off: return "bus_off";
  }
  return "unknown";
}

TickFlag tick_flag(std::size_t index) noexcept { return static_cast<TickFlag>(1u << index); }

}  // namespace erm::executive
