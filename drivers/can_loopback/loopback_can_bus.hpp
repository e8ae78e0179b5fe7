#pragma once
// An in-process CAN bus with two nodes, for lockstep simulation and tests: the firmware holds
// node_a(), the simulated vehicle node_b(), and each sees a hal::CanPort exactly as it will
// see the SocketCAN driver, so the firmware cannot tell the two apart.
//
// The bus is instantaneous: a frame sent on one node is in the other node's receive queue
// when try_send returns, stamped with the clock's time of that send. A node never receives
// its own frames (SocketCAN's default too, without CAN_RAW_RECV_OWN_MSGS). Each direction
// has its own fixed queue of kQueueCapacity frames, held in the receiving node; a full queue
// refuses the frame and both sides count it, as a real bus loses it at the receiver.
//
// Not thread-safe, by design: both nodes and the clock are driven from one thread, in
// lockstep. A bus between processes is the SocketCAN driver's job (vcan), not this one's.

#include <cstddef>
#include <cstdint>

#include "hal/base/ring_buffer.hpp"
#include "hal/base/status.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/ports/clock.hpp"
#include "hal/types/can_frame.hpp"

namespace erm::drivers {

class LoopbackCanBus {
 public:
  static constexpr std::size_t kQueueCapacity = 64;  // frames per direction

  // `clock` stamps receive_time on delivery and must outlive the bus.
  explicit LoopbackCanBus(const hal::Clock& clock) noexcept;

  // The nodes point at each other and at the bus: the bus stays where it was built.
  LoopbackCanBus(const LoopbackCanBus&) = delete;
  LoopbackCanBus& operator=(const LoopbackCanBus&) = delete;

  hal::CanPort& node_a() noexcept { return node_a_; }  // e.g. the firmware
  hal::CanPort& node_b() noexcept { return node_b_; }  // e.g. the simulated vehicle

  // Fault injection: while bus off, both nodes report CanBusState::bus_off and try_send and
  // try_receive return io_error. Frames already queued stay queued, as in a socket's receive
  // buffer, and are delivered after recovery with their original receive times (the
  // firmware's timeouts judge their age).
  void set_bus_off(bool bus_off) noexcept { bus_off_ = bus_off; }

 private:
  class Node final : public hal::CanPort {
   public:
    Node(LoopbackCanBus& bus, Node& peer) noexcept : bus_(bus), peer_(peer) {}

    base::Status try_send(const hal::CanFrame& frame) noexcept override;
    base::Status try_receive(hal::CanFrame& out) noexcept override;
    hal::CanErrorState error_state() const noexcept override;

   private:
    // The peer's half of a send: queue the frame or count it as lost here.
    bool try_deliver(const hal::CanFrame& frame) noexcept;

    LoopbackCanBus& bus_;
    Node& peer_;
    base::RingBuffer<hal::CanFrame, kQueueCapacity> rx_queue_;
    std::uint32_t tx_errors_ = 0;
    std::uint32_t rx_overruns_ = 0;
  };

  const hal::Clock& clock_;
  bool bus_off_ = false;
  Node node_a_;
  Node node_b_;
};

}  // namespace erm::drivers
