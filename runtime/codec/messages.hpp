#pragma once
// The CAN messages between erm and the vehicle (layouts also in erm.dbc and README.md).
// All five: classic CAN, standard 11-bit ID, 8 data bytes, Intel (little-endian) signals, and the
// same protection, after AUTOSAR E2E:
//   byte 6 = alive counter 0..15 in the low nibble (high nibble 0),
//   byte 7 = CRC-8 SAE J1850 over the data ID (the CAN ID, low byte then high byte) followed by
//            bytes 0..6 — a frame replayed on another ID fails its CRC.
// Encoders always produce a frame their decoder accepts; decoders accept nothing else.

#include <cstddef>
#include <cstdint>

#include "hal/base/status.hpp"
#include "hal/types/action.hpp"
#include "hal/types/can_frame.hpp"
#include "hal/types/vehicle_status.hpp"

namespace erm::codec {

inline constexpr std::uint32_t kPolicyCommandId = 0x110;    // policy ECU -> erm: the action the trained policy wants
inline constexpr std::uint32_t kTestTriggerId = 0x111;      // test bench -> erm: the manual trigger (the paper's 30 km/h tests)
inline constexpr std::uint32_t kActuatorCommandId = 0x120;  // erm -> actuators: the action to apply
inline constexpr std::uint32_t kVehicleStatusId = 0x130;    // vehicle -> erm: speed, yaw rate, steering angle
inline constexpr std::uint32_t kErmStatusId = 0x140;        // erm -> bus: state, e_t, margin, faults (for loggers, the HMI)
inline constexpr std::uint8_t kMessageLength = 8;

inline constexpr std::uint8_t kAliveCounterByte = 6;
inline constexpr std::uint8_t kCrcByte = 7;

// ActuatorCommand's and ErmStatus's state (bits 32..33). The values are erm::executive::SupervisorState's (monitoring 0,
// responding 1, failsafe 2, runtime/executive/supervisor_state.hpp); kept equal by hand because
// the codec must not depend on the executive.
inline constexpr std::uint8_t kSupervisorMonitoring = 0;
inline constexpr std::uint8_t kSupervisorResponding = 1;
inline constexpr std::uint8_t kSupervisorFailsafe = 2;
inline constexpr std::uint8_t kMaxResponseStep = 30;  // = executive::kMaxResponseSteps (the GP's capacity)

// VehicleStatus's scaling (erm.dbc): speed u16 x 0.01 m/s (0..655.35), yaw rate and steering
// angle i16 x 0.0001 rad/s and rad (+-3.2767).
inline constexpr double kSpeedResolution_mps = 0.01;
inline constexpr double kAngleResolution_rad = 0.0001;

// ErmStatus's scaling (erm.dbc): e_t u16 x 0.25 (0..16383.5; raw 0xFFFF: no e_t this tick),
// the detection margin i16 x 0.25 (-8192..8191.5, clamped; raw -32768: none).
inline constexpr double kErrorResolution = 0.25;
inline constexpr std::uint16_t kErrorNotAvailable = 0xFFFF;
inline constexpr std::int16_t kMarginNotAvailable = -32768;

// ErmStatus's fault bits (bits 40..43).
inline constexpr std::uint8_t kFaultFrameStale = 1U << 0;    // no fresh camera frame within its timeout
inline constexpr std::uint8_t kFaultPolicyStale = 1U << 1;   // no valid policy command within its timeout
inline constexpr std::uint8_t kFaultVehicleStale = 1U << 2;  // no valid vehicle status within its timeout
inline constexpr std::uint8_t kFaultObservation = 1U << 3;   // a fresh frame gave no usable e_t
inline constexpr std::uint8_t kFaultMask = 0x0F;

struct PolicyCommand {
  hal::Action action{};
};

struct TestTrigger {
  bool manual_trigger = false;
};

struct ActuatorCommand {
  hal::Action action = hal::kSafeAction;
  std::uint8_t supervisor_state = kSupervisorFailsafe;
  std::uint8_t response_step = 0;  // i = 1..N while responding, else 0
  // The camera frame the action was computed from: its sequence number mod 256 (0 before the
  // first frame). The lockstep handshake: a simulator in lockstep applies only the command that
  // echoes the frame it published (README, "Two processes"); in real time it dates the command.
  std::uint8_t frame_echo = 0;
};

// What erm reports on the bus every tick, after its actuator command.
struct ErmStatus {
  std::uint8_t supervisor_state = kSupervisorFailsafe;
  std::uint8_t response_step = 0;  // i = 1..N while responding, else 0
  double error = 0.0;              // e_t (METHOD.md D1's unit); NaN: none this tick
  double margin = 0.0;             // the detector's margin over ULe; NaN: none (window not full)
  bool detector_armed = false;
  std::uint8_t faults = 0;           // kFault* bits
  std::uint8_t deadline_misses = 0;  // ticks that ended after their deadline, counted mod 16
};

// Why a decoder refused a frame, for tests and logs; the first failing check is reported, in
// this order.
enum class DecodeError : std::uint8_t {
  none,
  unknown_message,  // expected_id is not one of ours
  wrong_id,
  extended_id,
  not_classic,   // FD format or bit-rate switch
  wrong_length,  // length != 8
  crc_mismatch,
  counter_high_nibble,  // byte 6 above 15
  reserved_not_zero,    // a reserved bit or byte is set
  value_out_of_range,   // supervisor_state > 2 or response_step > 30
};

inline constexpr std::size_t kDecodeErrorCount = static_cast<std::size_t>(DecodeError::value_out_of_range) + 1;

const char* to_string(DecodeError error) noexcept;  // stable, lower-case, never null

// The first reason `frame` is not a valid message with identifier `expected_id`, or none.
// The decoders below refuse exactly the frames for which this is not none.
DecodeError check(const hal::CanFrame& frame, std::uint32_t expected_id) noexcept;

// Encoders: the action is sanitised (hal::sanitize) and quantised as round(a × 65535); the alive
// counter is taken mod 16. ActuatorCommand fields outside their domain are clamped so that the
// frame still decodes: a supervisor_state above failsafe is sent as failsafe (the cautious
// reading), a response_step above 30 as 30. VehicleStatus values are rounded to their
// resolution and clamped to their range; a NaN is sent as 0.
hal::CanFrame encode(const PolicyCommand& message, std::uint8_t alive_counter) noexcept;
hal::CanFrame encode(const TestTrigger& message, std::uint8_t alive_counter) noexcept;
hal::CanFrame encode(const ActuatorCommand& message, std::uint8_t alive_counter) noexcept;
hal::CanFrame encode(const hal::VehicleStatus& message, std::uint8_t alive_counter) noexcept;
hal::CanFrame encode(const ErmStatus& message, std::uint8_t alive_counter) noexcept;

// Decoders: ok and `out`/`alive_counter` written, or invalid_argument and both untouched. The
// sequence check of the counter is the caller's (AliveCounterCheck): it needs per-sender state.
base::Status decode(const hal::CanFrame& frame, PolicyCommand& out, std::uint8_t& alive_counter) noexcept;
base::Status decode(const hal::CanFrame& frame, TestTrigger& out, std::uint8_t& alive_counter) noexcept;
base::Status decode(const hal::CanFrame& frame, ActuatorCommand& out, std::uint8_t& alive_counter) noexcept;
base::Status decode(const hal::CanFrame& frame, hal::VehicleStatus& out, std::uint8_t& alive_counter) noexcept;
base::Status decode(const hal::CanFrame& frame, ErmStatus& out, std::uint8_t& alive_counter) noexcept;

}  // namespace erm::codec
