#include "runtime/ecu/ecu.hpp"

#include <limits>

#include "runtime/codec/messages.hpp"

namespace erm::ecu {

// The actuator command carries the supervisor's state as the codec's numbers.
static_assert(codec::kSupervisorMonitoring == static_cast<std::uint8_t>(executive::SupervisorState::monitoring));
static_assert(codec::kSupervisorResponding == static_cast<std::uint8_t>(executive::SupervisorState::responding));
static_assert(codec::kSupervisorFailsafe == static_cast<std::uint8_t>(executive::SupervisorState::failsafe));
static_assert(codec::kMaxResponseStep == executive::kMaxResponseSteps);

Ecu::Ecu(executive::ObservationModel& model, bo::Responder& responder, hal::CameraSource& camera,
         hal::CanPort& bus, const hal::Clock& clock, const hal::Clock* compute_clock) noexcept
    : supervisor_(model, responder, compute_clock), camera_(camera), bus_(bus), clock_(clock) {}

base::Status Ecu::configure(const executive::SupervisorConfig& config) noexcept {
  return supervisor_.configure(config);
}

executive::TickOutput Ecu::tick(std::uint64_t deadline_misses) noexcept {
  read_camera();
  read_bus();
  executive::TickInputs in;
  in.now = clock_.now();
  in.frame = have_frame_ ? &frame_ : nullptr;
  in.policy_action = policy_action_;
  in.policy_timestamp = policy_received_;
  in.manual_trigger = manual_trigger_;
  in.vehicle = vehicle_;
  in.vehicle_timestamp = vehicle_received_;
  in.bus_off = bus_.error_state().bus_state == hal::CanBusState::bus_off;
  const executive::TickOutput out = supervisor_.tick(in);
  send_actuator_command(out);
  send_status(out, deadline_misses);
  return out;
}

void Ecu::read_camera() noexcept {
  // Latest wins; on empty or a fault the previous frame stays, and its age is the supervisor's
  // frame timeout.
  switch (camera_.try_read_latest(frame_)) {
    case base::Status::ok:
      have_frame_ = true;
      ++counters_.frames_received;
      break;
    case base::Status::empty: break;
    default: ++counters_.camera_faults; break;
  }
}

namespace {

// Decodes `frame` into `out` and checks its alive counter: true if the message may be used.
template <class Message>
bool accept(const hal::CanFrame& frame, Message& out, codec::AliveCounterCheck& sequence, PortCounters& counters) noexcept {
  std::uint8_t counter = 0;
  if (codec::decode(frame, out, counter) != base::Status::ok) {
    ++counters.rejected_format;  // the reason is asked for only then: a good frame is checked once
    ++counters.rejected_by_reason[static_cast<std::size_t>(codec::check(frame, frame.id))];
    return false;
  }
  const codec::CounterVerdict verdict = sequence.check(counter);
  if (!codec::accepted(verdict)) {
    ++counters.rejected_counter;
    ++(verdict == codec::CounterVerdict::repeated ? counters.counter_repeated : counters.counter_out_of_sequence);
    return false;
  }
  if (verdict == codec::CounterVerdict::ok_some_lost) ++counters.counter_gaps;
  return true;
}

}  // namespace

void Ecu::read_bus() noexcept {
  hal::CanFrame frame;
  for (int i = 0; i < kMaxFramesPerTick; ++i) {
    const base::Status status = bus_.try_receive(frame);
    if (status == base::Status::empty) return;
    if (status != base::Status::ok) {
      ++counters_.bus_faults;
      return;
    }
    if (frame.extended_id) {
      ++counters_.foreign_frames;
    } else if (frame.id == codec::kPolicyCommandId) {
      codec::PolicyCommand command;
      if (!accept(frame, command, policy_counter_, counters_)) continue;
      policy_action_ = command.action;
      policy_received_ = frame.receive_time;
      ++counters_.policy_accepted;
    } else if (frame.id == codec::kVehicleStatusId) {
      hal::VehicleStatus motion;
      if (!accept(frame, motion, status_counter_, counters_)) continue;
      vehicle_ = motion;
      vehicle_received_ = frame.receive_time;
      ++counters_.status_accepted;
    } else if (frame.id == codec::kTestTriggerId) {
      codec::TestTrigger trigger;
      if (!accept(frame, trigger, trigger_counter_, counters_)) continue;
      manual_trigger_ = trigger.manual_trigger;
      ++counters_.trigger_accepted;
    } else if (frame.id == codec::kActuatorCommandId || frame.id == codec::kErmStatusId) {
      ++counters_.id_conflicts;  // a node never reads back its own frames: someone else sends them
    } else {
      ++counters_.foreign_frames;
    }
  }
}

void Ecu::send_actuator_command(const executive::TickOutput& out) noexcept {
  codec::ActuatorCommand command;
  command.action = out.action;
  command.supervisor_state = static_cast<std::uint8_t>(out.state);
  command.response_step = static_cast<std::uint8_t>(out.response_step);
  command.frame_echo = have_frame_ ? static_cast<std::uint8_t>(frame_.sequence & 0xFFU) : 0;
  const base::Status status = bus_.try_send(codec::encode(command, actuator_counter_.next()));
  if (status == base::Status::ok) {
    ++counters_.actuator_sent;
  } else {
    ++counters_.actuator_send_failed;
    if (status == base::Status::io_error) ++counters_.bus_faults;
  }
}

// After the actuator command, so that a full queue costs the status, never the command.
void Ecu::send_status(const executive::TickOutput& out, std::uint64_t deadline_misses) noexcept {
  using executive::TickFlag;
  const auto fault = [&](TickFlag flag, std::uint8_t bit) { return has(out.flags, flag) ? bit : std::uint8_t{0}; };
  codec::ErmStatus status;
  status.supervisor_state = static_cast<std::uint8_t>(out.state);
  status.response_step = static_cast<std::uint8_t>(out.response_step);
  status.error = out.error;  // NaN on a tick without e_t
  status.margin = has(out.flags, TickFlag::detector_ready) ? out.margin : std::numeric_limits<double>::quiet_NaN();
  status.detector_armed = has(out.flags, TickFlag::detector_armed);
  status.faults = static_cast<std::uint8_t>(fault(TickFlag::frame_stale, codec::kFaultFrameStale) |
                                            fault(TickFlag::policy_stale, codec::kFaultPolicyStale) |
                                            fault(TickFlag::vehicle_stale, codec::kFaultVehicleStale) |
                                            fault(TickFlag::observation_fault, codec::kFaultObservation));
  status.deadline_misses = static_cast<std::uint8_t>(deadline_misses % 16);
  const base::Status sent = bus_.try_send(codec::encode(status, erm_status_counter_.next()));
  if (sent == base::Status::ok) {
    ++counters_.status_sent;
  } else {
    ++counters_.status_send_failed;
    if (sent == base::Status::io_error) ++counters_.bus_faults;
  }
}

}  // namespace erm::ecu
