#include "runtime/ecu/lockstep.hpp"

#include "hal/types/time.hpp"
#include "runtime/codec/messages.hpp"

namespace erm::ecu {

LockstepPorts::LockstepPorts(hal::CanPort& bus, hal::CameraSource& camera) noexcept
    : real_bus_(bus), real_camera_(camera) {}

LockstepPoll LockstepPorts::poll() noexcept {
  bool tick_closed = false;
  hal::CanFrame frame;
  for (std::size_t reads = 0; reads <= kCapacity && !tick_closed; ++reads) {
    if (real_bus_.try_receive(frame) != base::Status::ok) break;
    if (collected_.push(frame)) ++counters_.frames_dropped;
    // Whatever its content: the node judges the message, the handshake only its place.
    tick_closed = !frame.extended_id && frame.id == codec::kVehicleStatusId;
  }
  if (!tick_closed) return LockstepPoll::waiting;

  // The camera's answer is handed to the node as it came (a fault is the node's to count).
  camera_status_ = real_camera_.try_read_latest(frame_);
  if (camera_status_ == base::Status::ok) {
    clock_.sleep_until(frame_.timestamp);
    started_ = true;
  } else {
    ++counters_.frames_missing;
    if (started_) clock_.advance(hal::kTickPeriod);
  }
  ++counters_.ticks_ready;
  return LockstepPoll::ready;
}

base::Status LockstepPorts::Bus::try_receive(hal::CanFrame& out) noexcept {
  if (!ports_.collected_.try_pop(out)) return base::Status::empty;
  out.receive_time = ports_.clock_.now();  // the tick's instant, as the in-process bus stamps
  return base::Status::ok;
}

base::Status LockstepPorts::Camera::try_read_latest(hal::Image& out) noexcept {
  const base::Status status = ports_.camera_status_;
  ports_.camera_status_ = base::Status::empty;  // once per tick
  if (status == base::Status::ok) out = ports_.frame_;
  return status;
}

}  // namespace erm::ecu
