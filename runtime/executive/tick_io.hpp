#pragma once
// What one tick reads and what it produces. Plain structs copied by value (PX4's habit): the
// caller fills TickInputs from the ports, the supervisor returns a TickOutput, and the same
// TickOutput is the tick's telemetry record.

#include <cstddef>
#include <cstdint>
#include <limits>

#include "hal/base/status.hpp"
#include "hal/types/action.hpp"
#include "hal/types/image.hpp"
#include "hal/types/time.hpp"
#include "hal/types/vehicle_status.hpp"
#include "runtime/executive/supervisor_state.hpp"

namespace erm::executive {

struct TickInputs {
  hal::TimePoint now{};                // this tick's time on the monotonic time line
  const hal::Image* frame = nullptr;   // the newest camera frame (its timestamp and sequence
                                       // are inside); nullptr: none has ever arrived
  hal::Action policy_action{};         // what the policy wants now
  hal::TimePoint policy_timestamp{};   // when that command was received
  bool manual_trigger = false;         // a response starts on its rising edge (the 30 km/h tests)
  hal::VehicleStatus vehicle{};        // the vehicle's newest report of its motion
  hal::TimePoint vehicle_timestamp{};  // when it was received
  bool bus_off = false;                // the CAN controller is bus-off: nothing we send arrives
};

// Per-tick facts, one bit each, for telemetry and for tests that ask "why".
enum class TickFlag : std::uint16_t {
  frame_stale = 1u << 0,
  frame_repeated = 1u << 1,  // same sequence number as the previous tick's frame
  policy_stale = 1u << 2,
  policy_not_finite = 1u << 3,
  observation_fault = 1u << 4,  // no usable e_t from a fresh frame
  responder_fault = 1u << 5,
  manual_trigger = 1u << 6,   // a rising edge was seen this tick (acted on or not)
  detector_ready = 1u << 7,   // the detector's window was full this tick
  detector_fired = 1u << 8,   // the detector predicts an emergency (acted on only when armed)
  vehicle_stale = 1u << 9,    // no vehicle status within vehicle_timeout_ms, or an implausible one
  detector_armed = 1u << 10,  // the window held steady driving (detector_arming.hpp)
  bus_off = 1u << 11,         // the CAN port reported bus-off
};
inline constexpr std::size_t kTickFlagCount = 12;

constexpr std::uint16_t bit(TickFlag flag) noexcept { return static_cast<std::uint16_t>(flag); }
constexpr bool has(std::uint16_t flags, TickFlag flag) noexcept { return (flags & bit(flag)) != 0; }
const char* to_string(TickFlag flag) noexcept;
TickFlag tick_flag(std::size_t index) noexcept;  // index < kTickFlagCount: the flag with bit `index`

struct TickOutput {
  std::uint64_t tick = 0;                                            // 0, 1, ... since configure()/reset()
  hal::TimePoint now{};                                              // TickInputs::now
  hal::Action action = hal::kSafeAction;                             // apply this; always in [0, 1]^2
  double error = std::numeric_limits<double>::quiet_NaN();           // e_t; NaN when there was none
  double detector_input = std::numeric_limits<double>::quiet_NaN();  // the signal the detector watched (e_t or the corridor's)
  double margin = 0.0;                                               // the detector's margin (0 unless it ran with a full window)
  std::uint32_t compute_us = 0;                                      // the tick's own compute time (0 without a compute clock)
  std::uint16_t response_step = 0;                                   // i = 1..N when the responder ran this tick, else 0
  std::uint16_t flags = 0;                                           // TickFlag bits
  SupervisorState state = SupervisorState::failsafe;                 // the state whose rule chose `action`
  base::Status responder_status = base::Status::ok;
};

}  // namespace erm::executive
