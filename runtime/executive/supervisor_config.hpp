#pragma once
// The supervisor's configuration: the detector's (METHOD.md section 4), the response length N,
// and the failsafe's timeouts and recovery rule. Validated once at configuration, with a
// message naming the field; the tick never re-checks it.

#include <cstddef>
#include <cstdint>

#include "algorithms/detection/corridor.hpp"
#include "algorithms/detection/emergency_detector.hpp"
#include "runtime/executive/detector_arming.hpp"

namespace erm::executive {

// Which e_t the detector watches. The responder always minimises the whole frame's (METHOD.md
// section 5).
enum class DetectorSignal : std::uint8_t {
  whole_frame,  // the paper's: e_t over every pixel
  corridor,     // e_t over the drivable corridor ahead (algorithms/detection/corridor.hpp)
};

struct SupervisorConfig {
  detection::DetectorConfig detector{};
  DetectorSignal signal = DetectorSignal::whole_frame;
  detection::CameraGeometry camera{};    // for the corridor
  detection::CorridorConfig corridor{};  // the corridor's width and reach
  ArmingConfig arming{};                 // when the detector may fire (detector_arming.hpp)
  // N: ticks the responder owns the actuators, counting the trigger tick. Configure the
  // responder with the same N (GpUcbResponder refuses steps beyond its own).
  std::size_t response_steps = 30;
  // Two periods at 20 Hz: one late or missing frame/command is tolerated, two are not.
  std::int64_t frame_timeout_ms = 100;
  std::int64_t policy_timeout_ms = 100;
  std::int64_t vehicle_timeout_ms = 100;  // only checked when arming.require_steady
  // Healthy ticks in a row that end the failsafe (10 = 0.5 s at 20 Hz): an input that
  // flickers between good and bad keeps the vehicle braking.
  std::size_t recovery_ticks = 10;
};

// The detector's presets: the paper's rule (METHOD.md section 4, the reproduction) and the
// product default (beyond the paper, chosen by erm-sim detector-study's stated rule:
// docs/report/detector.md): 3 of the last 3 corridor errors over ULe. Each sets the rule and
// the signal; ULe stays the caller's (it belongs to the place and the preset together).
enum class DetectorPreset : std::uint8_t { paper,
                                           product };
void apply_preset(SupervisorConfig& config, DetectorPreset preset) noexcept;
// The rule and the signal are the preset's (ULe, camera and corridor aside).
bool matches_preset(const SupervisorConfig& config, DetectorPreset preset) noexcept;
const char* to_string(DetectorPreset preset) noexcept;

inline constexpr std::size_t kMaxResponseSteps = 30;  // the GP's capacity
inline constexpr std::int64_t kMaxTimeoutMs = 10'000;
inline constexpr std::size_t kMaxRecoveryTicks = 1'000;

// "" if valid, else one line naming the field and its allowed range.
const char* validate(const SupervisorConfig& config) noexcept;

}  // namespace erm::executive
