#pragma once
// The supervisor: one function per tick that turns a camera frame and the policy's command into
// the action to apply (METHOD.md section 1). frame -> observation model -> e_t -> detector ->
// state machine -> responder or policy -> action. Bounded work, no heap, no exceptions.
//
// States and transitions (each logged with its reason and tick; see README.md):
//   monitoring -> responding  the detector fires, or the manual trigger rises. The response
//                             starts on that tick: response step 1 is applied at once.
//   responding -> monitoring  after N response steps, at the start of the next tick.
//   any        -> failsafe    frame stale, policy command stale, NaN in the policy's action,
//                             no usable e_t, a response step with an unusable status, or (when
//                             the arming rule needs the speed) the vehicle status stale.
//   failsafe   -> monitoring  on the recovery_ticks-th healthy tick in a row; that tick is
//                             already a monitoring tick (its action is the policy's).
// The supervisor starts in failsafe: nothing is trusted before the inputs prove healthy.
//
// The detector watches config.signal: the whole frame's e_t (the paper's) or the corridor's,
// over the mask of the path's curvature (yaw rate / speed from the vehicle's status). The
// responder is always given the whole frame's e_t.
//
// Re-arm rule (the detector's window):
//   - it holds the errors of consecutive ticks only: a tick without a usable e_t clears it;
//   - it is frozen while responding (the responder got its contents at the trigger) and
//     cleared when the response ends, either way. So after a response the detector must see M
//     fresh errors before it can fire again, and never re-fires on the rise that triggered it;
//   - in failsafe it keeps filling from usable e_t (a firing there is ignored);
//   - a firing starts a response only while the detector is armed: its window held steady
//     driving under the policy (detector_arming.hpp). After the start-up failsafe and after
//     every response that takes M steady ticks at the least.

#include <array>
#include <cstddef>
#include <cstdint>

#include "algorithms/bo/responder.hpp"
#include "algorithms/detection/corridor.hpp"
#include "algorithms/detection/emergency_detector.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/ports/clock.hpp"
#include "runtime/executive/detector_arming.hpp"
#include "runtime/executive/observation_model.hpp"
#include "runtime/executive/supervisor_config.hpp"
#include "runtime/executive/supervisor_state.hpp"
#include "runtime/executive/tick_io.hpp"

namespace erm::executive {

class Supervisor {
 public:
  static constexpr std::size_t kTelemetryCapacity = 2048;  // ~100 s at 20 Hz
  static constexpr std::size_t kTransitionCapacity = 256;
  using TelemetryRing = base::RingBuffer<TickOutput, kTelemetryCapacity>;
  using TransitionLog = base::RingBuffer<Transition, kTransitionCapacity>;

  // `model` and `responder` must outlive the supervisor. `compute_clock`, if given, times each
  // tick for the telemetry (the PosixClock in real time; a SimulatedClock gives 0 in lockstep).
  Supervisor(ObservationModel& model, bo::Responder& responder,
             const hal::Clock* compute_clock = nullptr) noexcept;

  // invalid_argument (nothing changed) unless validate(config) is ""; else applies it and
  // resets.
  base::Status configure(const SupervisorConfig& config) noexcept;
  const SupervisorConfig& config() const noexcept { return config_; }

  // Back to the start-up state (failsafe, tick 0, empty logs and window).
  void reset() noexcept;

  TickOutput tick(const TickInputs& inputs) noexcept;

  SupervisorState state() const noexcept { return state_; }
  std::uint64_t ticks() const noexcept { return tick_; }
  std::size_t response_step() const noexcept { return response_step_; }  // last step applied
  const detection::EmergencyDetector& detector() const noexcept { return detector_; }
  const DetectorArming& arming() const noexcept { return arming_; }

  // The newest records; when full the oldest are overwritten (and counted). Host code drains
  // them between ticks with try_pop.
  base::IRingBuffer<TickOutput>& telemetry() noexcept { return telemetry_; }
  const base::IRingBuffer<TickOutput>& telemetry() const noexcept { return telemetry_; }
  std::uint64_t telemetry_overwritten() const noexcept { return telemetry_overwritten_; }
  base::IRingBuffer<Transition>& transitions() noexcept { return transitions_; }
  const base::IRingBuffer<Transition>& transitions() const noexcept { return transitions_; }
  std::uint64_t transitions_overwritten() const noexcept { return transitions_overwritten_; }

 private:
  struct Assessment;  // this tick's inputs, judged
  Assessment assess(const TickInputs& inputs) noexcept;
  void step_detector(const Assessment& a, TickOutput& out) noexcept;
  void reset_detector() noexcept;
  void start_response(TransitionReason reason) noexcept;
  void step_response(const Assessment& a, hal::Action policy, TickOutput& out) noexcept;
  void enter(SupervisorState to, TransitionReason reason) noexcept;

  ObservationModel& model_;
  bo::Responder& responder_;
  const hal::Clock* compute_clock_;
  SupervisorConfig config_{};
  detection::EmergencyDetector detector_;
  DetectorArming arming_;
  detection::CorridorMasks corridor_masks_;  // built at configure when the signal is the corridor

  SupervisorState state_ = SupervisorState::failsafe;
  std::uint64_t tick_ = 0;
  std::size_t response_step_ = 0;
  std::size_t healthy_ticks_ = 0;
  bool manual_trigger_before_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;

  // The whole frame's e_t over the detector's window (the same ticks): the responder's
  // smoothing history at a trigger.
  base::RingBuffer<double, detection::EmergencyDetector::kMaxWindow> recent_errors_;
  std::array<double, detection::EmergencyDetector::kMaxWindow> errors_before_{};
  TelemetryRing telemetry_;
  std::uint64_t telemetry_overwritten_ = 0;
  TransitionLog transitions_;
  std::uint64_t transitions_overwritten_ = 0;
};

}  // namespace erm::executive
