#pragma once
// The supervisor's states, why it changes them, and one entry of its transition log. Enums and
// integers only: a transition is recorded on the tick path without a string in sight; names
// are for the host tools that write the log out.

#include <cstdint>

namespace erm::executive {

enum class SupervisorState : std::uint8_t {
  monitoring,  // the policy's action passes through; the detector runs every tick
  responding,  // the responder owns the actuators for N ticks
  failsafe,    // an input is stale or invalid: full brake, wheels straight
};

enum class TransitionReason : std::uint8_t {
  detector_fired,          // monitoring -> responding
  manual_trigger,          // monitoring -> responding (rising edge of the trigger input)
  response_complete,       // responding -> monitoring after N response steps
  frame_stale,             // -> failsafe: no frame, older than frame_timeout_ms, or dated after now
  policy_stale,            // -> failsafe: policy command older than policy_timeout_ms, or dated after now
  policy_not_finite,       // -> failsafe: NaN/Inf in the policy's action
  observation_not_finite,  // -> failsafe: the model reported not_finite, or e_t is NaN/Inf
  observation_invalid,     // -> failsafe: any other model failure, or e_t outside [0, 12288]
  responder_fault,         // -> failsafe: a response step returned an unusable status
  inputs_recovered,        // failsafe -> monitoring after recovery_ticks healthy ticks in a row
  vehicle_stale,           // -> failsafe: the arming rule needs the speed, and no vehicle status
                           //    came within vehicle_timeout_ms (or dated after now), or its
                           //    speed is NaN, infinite or negative
  bus_off,                 // -> failsafe: the CAN port is bus-off (our commands reach no one)
};

struct Transition {
  std::uint64_t tick = 0;  // the tick on which the new state took effect
  SupervisorState from = SupervisorState::failsafe;
  SupervisorState to = SupervisorState::failsafe;
  TransitionReason reason = TransitionReason::inputs_recovered;
};

const char* to_string(SupervisorState state) noexcept;
const char* to_string(TransitionReason reason) noexcept;

}  // namespace erm::executive
