#pragma once
// CAN port: one bus as the firmware sees it. Send and receive never block: a full transmit
// queue or an empty receive queue is a status, and the caller decides what to drop.

#include <cstdint>

#include "hal/base/status.hpp"
#include "hal/types/can_frame.hpp"

namespace erm::hal {

// ISO 11898-1 fault confinement, as the controller reports it.
enum class CanBusState : std::uint8_t { error_active,
                                        error_passive,
                                        bus_off };

struct CanErrorState {
  CanBusState bus_state = CanBusState::error_active;
  std::uint32_t tx_errors = 0;    // frames the port failed to queue or send
  std::uint32_t rx_overruns = 0;  // frames lost because the receive queue was full
};

class CanPort {
 public:
  virtual ~CanPort() = default;

  // Queues one frame: ok, capacity_exceeded (queue full, frame dropped), invalid_argument
  // (frame not valid for this bus), io_error (bus off or driver failure).
  virtual base::Status try_send(const CanFrame& frame) noexcept = 0;

  // Takes the oldest received frame into `out` with its receive time: ok, empty, io_error.
  virtual base::Status try_receive(CanFrame& out) noexcept = 0;

  virtual CanErrorState error_state() const noexcept = 0;
};

}  // namespace erm::hal
