#include "drivers/can_loopback/loopback_can_bus.hpp"

namespace erm::drivers {

// Each node names the other before the other is constructed: only its address is taken here.
LoopbackCanBus::LoopbackCanBus(const hal::Clock& clock) noexcept
    : clock_(clock), node_a_(*this, node_b_), node_b_(*this, node_a_) {}

base::Status LoopbackCanBus::Node::try_send(const hal::CanFrame& frame) noexcept {
  // Validity first, as the SocketCAN socket layer checks a frame before it reaches the device.
  if (!hal::is_valid(frame)) {
    ++tx_errors_;
    return base::Status::invalid_argument;
  }
  if (bus_.bus_off_) {
    ++tx_errors_;  // a frame the port failed to send, like any other (hal::CanErrorState)
    return base::Status::io_error;
  }
  if (!peer_.try_deliver(frame)) {
    ++tx_errors_;
    return base::Status::capacity_exceeded;
  }
  return base::Status::ok;
}

bool LoopbackCanBus::Node::try_deliver(const hal::CanFrame& frame) noexcept {
  hal::CanFrame delivered = frame;
  delivered.receive_time = bus_.clock_.now();  // the bus is instantaneous: received as sent
  if (rx_queue_.try_push(delivered)) return true;
  ++rx_overruns_;
  return false;
}

base::Status LoopbackCanBus::Node::try_receive(hal::CanFrame& out) noexcept {
  if (bus_.bus_off_) return base::Status::io_error;
  return rx_queue_.try_pop(out) ? base::Status::ok : base::Status::empty;
}

hal::CanErrorState LoopbackCanBus::Node::error_state() const noexcept {
  hal::CanErrorState state;
  state.bus_state = bus_.bus_off_ ? hal::CanBusState::bus_off : hal::CanBusState::error_active;
  state.tx_errors = tx_errors_;
  state.rx_overruns = rx_overruns_;
  return state;
}

}  // namespace erm::drivers
