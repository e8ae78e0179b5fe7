#include "runtime/executive/supervisor_state.hpp"

namespace erm::executive {

const char* to_string(SupervisorState state) noexcept {
  switch (state) {
    case SupervisorState::monitoring: return "monitoring";
    case SupervisorState::responding: return "responding";
    case SupervisorState::failsafe: return "failsafe";
  }
  return "unknown";
}

const char* to_string(TransitionReason reason) noexcept {
  switch (reason) {
    case TransitionReason::detector_fired: return "detector_fired";
    case TransitionReason::manual_trigger: return "manual_trigger";
    case TransitionReason::response_complete: return "response_complete";
    case TransitionReason::frame_stale: return "frame_stale";
    case TransitionReason::policy_stale: return "policy_stale";
    case TransitionReason::policy_not_finite: return "policy_not_finite";
    case TransitionReason::observation_not_finite: return "observation_not_finite";
    case TransitionReason::observation_invalid: return "observation_invalid";
    case TransitionReason::responder_fault: return "responder_fault";
    case TransitionReason::inputs_recovered: return "inputs_recovered";
    case TransitionReason::vehicle_stale: return "vehicle_stale";
    case TransitionReason::bus_off: return "bus_off";
  }
  return "unknown";
}

}  // namespace erm::executive
