#include "runtime/executive/supervisor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>

#include "algorithms/bo/acquisition.hpp"

namespace erm::executive {

static_assert(kMaxResponseSteps == bo::kMaxResponseSteps, "N is bounded by the response GP's capacity");

namespace {

// Fresh: received no longer than the timeout ago (the boundary itself is still fresh). A time
// stamp after `now` cannot happen on one monotonic time line, so it is not trusted either.
bool fresh(hal::TimePoint stamp, hal::TimePoint now, std::int64_t timeout_ms) noexcept {
  const hal::Duration age = now - stamp;
  return age >= hal::Duration::zero() && age <= std::chrono::milliseconds(timeout_ms);
}

std::uint32_t to_microseconds(hal::Duration elapsed) noexcept {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(elapsed).count();
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(us, 0, std::numeric_limits<std::uint32_t>::max()));
}

}  // namespace

struct Supervisor::Assessment {
  std::uint16_t flags = 0;
  bool has_fault = false;
  TransitionReason fault = TransitionReason::frame_stale;  // the first fault found, if any
  bool error_usable = false;
  double error = std::numeric_limits<double>::quiet_NaN();           // the whole frame's e_t
  double detector_input = std::numeric_limits<double>::quiet_NaN();  // config.signal's e_t
  bool trigger_rose = false;
  double vehicle_speed_mps = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown or stale

  void add_fault(TickFlag flag, TransitionReason reason) noexcept {
    flags = static_cast<std::uint16_t>(flags | bit(flag));
    if (!has_fault) fault = reason;
    has_fault = true;
  }
  void add(TickFlag flag) noexcept { flags = static_cast<std::uint16_t>(flags | bit(flag)); }
};

Supervisor::Supervisor(ObservationModel& model, bo::Responder& responder, const hal::Clock* compute_clock) noexcept
    : model_(model), responder_(responder), compute_clock_(compute_clock) {
  (void)configure(SupervisorConfig{});
}

base::Status Supervisor::configure(const SupervisorConfig& config) noexcept {
  if (*validate(config) != '\0') return base::Status::invalid_argument;
  config_ = config;
  (void)detector_.configure(config.detector);  // valid: checked by validate()
  arming_.configure(config.arming, config.detector.window_size);
  if (config.signal == DetectorSignal::corridor) corridor_masks_.build(config.camera, config.corridor);
  reset();
  return base::Status::ok;
}

void Supervisor::reset() noexcept {
  state_ = SupervisorState::failsafe;
  tick_ = 0;
  response_step_ = 0;
  healthy_ticks_ = 0;
  manual_trigger_before_ = false;
  have_sequence_ = false;
  reset_detector();
  arming_.reset();
  telemetry_.clear();
  telemetry_overwritten_ = 0;
  transitions_.clear();
  transitions_overwritten_ = 0;
}

// Judges the inputs in a fixed order; the first fault found is the one a transition reports.
Supervisor::Assessment Supervisor::assess(const TickInputs& in) noexcept {
  Assessment a;
  a.trigger_rose = in.manual_trigger && !manual_trigger_before_;
  manual_trigger_before_ = in.manual_trigger;
  if (a.trigger_rose) a.add(TickFlag::manual_trigger);

  if (in.frame == nullptr || !fresh(in.frame->timestamp, in.now, config_.frame_timeout_ms)) {
    a.add_fault(TickFlag::frame_stale, TransitionReason::frame_stale);
  } else {
    if (have_sequence_ && in.frame->sequence == last_sequence_) a.add(TickFlag::frame_repeated);
    have_sequence_ = true;
    last_sequence_ = in.frame->sequence;
    const base::Result<double> e = model_.reconstruction_error(*in.frame);
    if (!e.ok() || !std::isfinite(e.value())) {
      const bool nan = e.status() == base::Status::not_finite || (e.ok() && !std::isfinite(e.value()));
      a.add_fault(TickFlag::observation_fault,
                  nan ? TransitionReason::observation_not_finite : TransitionReason::observation_invalid);
    } else if (e.value() < 0.0 || e.value() > detection::EmergencyDetector::kMaxError) {
      // No pair of 8-bit images gives this: the model is broken, not the scene unusual.
      a.add_fault(TickFlag::observation_fault, TransitionReason::observation_invalid);
    } else {
      a.error_usable = true;
      a.error = e.value();
      a.detector_input = e.value();
    }
  }
  if (a.error_usable && config_.signal == DetectorSignal::corridor) {
    // A stale or implausible status leaves the straight-ahead corridor (curvature 0).
    const bool known = fresh(in.vehicle_timestamp, in.now, config_.vehicle_timeout_ms);
    const double k = known ? detection::path_curvature(in.vehicle.yaw_rate_radps, in.vehicle.speed_mps,
                                                       config_.corridor.max_curvature_per_m)
                           : 0.0;
    const base::Result<double> c = model_.region_error(*in.frame, corridor_masks_.for_curvature(k));
    if (!c.ok() || !std::isfinite(c.value())) {
      a.error_usable = false;
      a.add_fault(TickFlag::observation_fault, TransitionReason::observation_invalid);
    } else {
      a.detector_input = c.value();
    }
  }

  if (!fresh(in.policy_timestamp, in.now, config_.policy_timeout_ms)) {
    a.add_fault(TickFlag::policy_stale, TransitionReason::policy_stale);
  }
  if (!std::isfinite(in.policy_action.a1) || !std::isfinite(in.policy_action.a2)) {
    a.add_fault(TickFlag::policy_not_finite, TransitionReason::policy_not_finite);
  }
  // Bus-off: the actuators hear nothing from us and fall back to their own safe state; the
  // supervisor agrees with them rather than act as if its commands arrived.
  if (in.bus_off) a.add_fault(TickFlag::bus_off, TransitionReason::bus_off);
  // The vehicle's speed matters only to the arming rule; without that rule it is not required.
  if (config_.arming.require_steady) {
    const double v = in.vehicle.speed_mps;
    if (!fresh(in.vehicle_timestamp, in.now, config_.vehicle_timeout_ms) || !std::isfinite(v) || v < 0.0) {
      a.add_fault(TickFlag::vehicle_stale, TransitionReason::vehicle_stale);
    } else {
      a.vehicle_speed_mps = v;
    }
  }
  return a;
}

TickOutput Supervisor::tick(const TickInputs& in) noexcept {
  const hal::TimePoint started = compute_clock_ != nullptr ? compute_clock_->now() : hal::TimePoint{};
  const Assessment a = assess(in);
  TickOutput out;
  out.tick = tick_;
  out.now = in.now;
  out.flags = a.flags;
  out.error = a.error;
  out.detector_input = a.detector_input;

  // A finished response hands control back before anything else is decided.
  if (state_ == SupervisorState::responding && response_step_ >= config_.response_steps) {
    reset_detector();
    enter(SupervisorState::monitoring, TransitionReason::response_complete);
  }
  // A fault wins in every state; a healthy tick counts towards leaving the failsafe.
  if (a.has_fault) {
    healthy_ticks_ = 0;
    if (state_ == SupervisorState::responding) reset_detector();
    if (state_ != SupervisorState::failsafe) enter(SupervisorState::failsafe, a.fault);
  } else if (state_ == SupervisorState::failsafe && ++healthy_ticks_ >= config_.recovery_ticks) {
    enter(SupervisorState::monitoring, TransitionReason::inputs_recovered);
  }

  if (state_ != SupervisorState::responding) step_detector(a, out);
  const bool armed = arming_.observe(state_ == SupervisorState::monitoring, a.vehicle_speed_mps);
  if (armed) out.flags = static_cast<std::uint16_t>(out.flags | bit(TickFlag::detector_armed));
  if (state_ == SupervisorState::monitoring) {
    if (a.trigger_rose) {
      start_response(TransitionReason::manual_trigger);
    } else if (armed && has(out.flags, TickFlag::detector_fired)) {
      start_response(TransitionReason::detector_fired);
    }
  }

  const hal::Action policy = hal::sanitize(in.policy_action);
  switch (state_) {
    case SupervisorState::monitoring: out.action = policy; break;
    case SupervisorState::responding: step_response(a, policy, out); break;
    case SupervisorState::failsafe: out.action = hal::kSafeAction; break;
  }
  out.state = state_;

  if (compute_clock_ != nullptr) out.compute_us = to_microseconds(compute_clock_->now() - started);
  if (telemetry_.push(out)) ++telemetry_overwritten_;
  ++tick_;
  return out;
}

void Supervisor::reset_detector() noexcept {
  detector_.reset();
  recent_errors_.clear();
}

void Supervisor::step_detector(const Assessment& a, TickOutput& out) noexcept {
  if (!a.error_usable) {
    reset_detector();  // the window holds consecutive ticks only
    return;
  }
  if (recent_errors_.size() == config_.detector.window_size) {
    double dropped = 0.0;
    (void)recent_errors_.try_pop(dropped);
  }
  (void)recent_errors_.push(a.error);
  const base::Result<detection::Detection> d = detector_.step(a.detector_input);
  if (!d.ok() || !d.value().ready) return;  // refusals cannot happen: assess() checked the range
  out.margin = d.value().margin;
  out.flags = static_cast<std::uint16_t>(out.flags | bit(TickFlag::detector_ready));
  if (d.value().fired) out.flags = static_cast<std::uint16_t>(out.flags | bit(TickFlag::detector_fired));
}

// The responder's smoothing history: the window's whole-frame errors without this tick's, oldest first.
void Supervisor::start_response(TransitionReason reason) noexcept {
  const auto& window = recent_errors_;
  const std::size_t before = window.empty() ? 0 : window.size() - 1;
  for (std::size_t k = 0; k < before; ++k) errors_before_[k] = window[k];
  responder_.begin(std::span<const double>(errors_before_.data(), before));
  response_step_ = 0;
  enter(SupervisorState::responding, reason);
}

void Supervisor::step_response(const Assessment& a, hal::Action policy, TickOutput& out) noexcept {
  ++response_step_;
  out.response_step = static_cast<std::uint16_t>(response_step_);
  const bo::ResponseStep step = responder_.step(a.error, policy);
  out.responder_status = step.status;
  if (!base::usable(step.status)) {
    // The responder's own fallback differs per status (policy action on capacity_exceeded);
    // while it owned the actuators, only the safe action is safe.
    out.flags = static_cast<std::uint16_t>(out.flags | bit(TickFlag::responder_fault));
    reset_detector();
    healthy_ticks_ = 0;
    enter(SupervisorState::failsafe, TransitionReason::responder_fault);
    out.action = hal::kSafeAction;
    return;
  }
  out.action = hal::sanitize(step.action);
}

void Supervisor::enter(SupervisorState to, TransitionReason reason) noexcept {
  if (transitions_.push(Transition{tick_, state_, to, reason})) ++transitions_overwritten_;
  state_ = to;
}

}  // namespace erm::executive
