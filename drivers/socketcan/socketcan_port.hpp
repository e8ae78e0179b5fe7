#pragma once
// hal::CanPort on a Linux SocketCAN interface (can0 on the vehicle, vcan0 for a simulator on the
// same host): one raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to the named interface. The
// firmware cannot tell it from the in-process loopback bus (drivers/can_loopback): same port,
// same contract (tests/contract/can_port_contract.hpp), with the differences a real bus makes
// listed under "Against the loopback bus" below.
//
// Opened once at start-up: open() checks the interface, sets every socket option and binds, and
// says in one line what failed (below). After that nothing is allocated: try_send and
// try_receive are one non-blocking system call each on stack buffers (try_receive: a bounded
// few), and error_state() is a copy.
//
// What the socket is told, each set explicitly (the kernel's defaults are named where they agree):
// - CAN_RAW_FILTER: the standard (11-bit) data frames of exactly the IDs the node consumes
//   (id/mask {id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}: no extended frame and no remote
//   frame passes), so the kernel drops the rest of the bus before it costs the node a system
//   call; an empty list receives no data frame at all. receive_all (tests, bus tools) takes every
//   data frame, standard and extended.
// - CAN_RAW_ERR_FILTER: the error frames that report the controller's state
//   (socketcan::kErrorFrameMask) -> error_state(); they are never returned as data frames.
// - CAN_RAW_LOOPBACK on (the default): every other socket on this host sees our frames as if
//   they came from the bus -- candump, a logger, and on vcan the simulator process, which has no
//   other way to receive them (a vcan forwards nothing that is not looped back).
// - CAN_RAW_RECV_OWN_MSGS off (the default): this socket never reads back its own frames, which
//   the node would take for the peer's (an ActuatorCommand read back as if from the vehicle),
//   as the loopback bus never delivers a node's frames to itself. Loopback still delivers them
//   to the *other* sockets, so two ports on one vcan talk to each other.
// - CAN_RAW_FD_FRAMES as configured: with fd off the socket neither sends nor receives FD frames,
//   and try_send refuses one (invalid_argument); with fd on the interface must be FD-capable
//   (MTU 72), checked at open.
// - SO_TIMESTAMPNS: the kernel's receive time with every frame (the frame's receive_time).
// - SO_RXQ_OVFL: the kernel's count of frames dropped because this socket's receive queue was
//   full (error_state().rx_overruns).
//
// Receive times: SO_TIMESTAMPNS stamps a frame with CLOCK_REALTIME when it reaches the socket
// layer; the port moves it onto the monotonic time line by the offset between CLOCK_REALTIME and
// CLOCK_MONOTONIC read right after the frame is taken (socketcan::monotonic_receive_time, which
// states the error: tens of nanoseconds, plus any NTP adjustment of the real-time clock during
// the frame's wait, clamped to no later than the receive).
//
// Error state (hal::CanErrorState):
// - bus_state follows the error frames (socketcan::decode_error_frame): bus-off -> bus_off,
//   error-passive -> error_passive, back to error-active or restarted -> error_active. It starts
//   error_active, or bus_off when the interface is up without carrier (a CAN driver drops the
//   carrier at bus-off until the restart). An error frame is read like any frame, so the state
//   changes when try_receive reaches it in the queue.
// - tx_errors: frames try_send refused (invalid, FD on a classic port, bus-off, full queue, a
//   failed send), plus each CAN_ERR_CRTL_TX_OVERFLOW the controller reports.
// - rx_overruns: the kernel's drop count (SO_RXQ_OVFL; it arrives with the next frame queued
//   after the drops, so it is current once try_receive has read that frame), plus each
//   CAN_ERR_CRTL_RX_OVERFLOW (a frame lost in the controller).
//
// Against the loopback bus:
// - A full receive queue on a real bus is the receiver's loss: the kernel drops the frame at the
//   receiving socket and counts it there (rx_overruns); the sender's send succeeded, as on a
//   wire, where a frame is transmitted whoever fails to keep it. try_send says
//   capacity_exceeded only when this host's own transmit path is full (EAGAIN, ENOBUFS: the
//   interface's queue on a busy or unacknowledged bus, or the socket's send buffer).
// - While bus-off, try_send returns io_error (counted); try_receive still returns the data
//   frames already in the socket's queue (received before the fault, stamped then: the
//   firmware's timeouts judge their age) and reads on through the error frames, which is how
//   the restart is seen; when there is no data frame it returns io_error rather than empty.
//
// Not thread-safe: one thread uses a port (two ports may live on two threads).

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hal/base/expected.hpp"
#include "hal/base/status.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/types/can_frame.hpp"

namespace erm::drivers {

struct SocketCanConfig {
  std::string interface;                   // "can0", "vcan0": at most 15 characters (IFNAMSIZ - 1)
  std::vector<std::uint32_t> receive_ids;  // standard IDs the node consumes; empty: none
  bool receive_all = false;                // every data frame instead (tests, bus tools); then receive_ids must be empty
  bool fd = false;                         // CAN FD frames (CAN_RAW_FD_FRAMES); needs an FD-capable interface
};

// "socketcan 'vcan0': socket(PF_CAN): Address family not supported by protocol (errno 97; this
// kernel has no CAN support)": a failed call of open() as one line, with a hint for the errno
// values whose cause is not in their text (no CAN in the kernel; no permission).
std::string socketcan_error(std::string_view interface, std::string_view call, int error);

class SocketCanPort final : public hal::CanPort {
 public:
  // Most frames try_receive reads past (error frames, frames it does not pass on) before it
  // returns without a data frame: a flood of error frames costs a bounded time per call, and the
  // rest is read on the next call.
  static constexpr int kMaxSkippedPerReceive = 16;

  // The socket on `config.interface`, or one line naming the interface and what failed:
  //   socketcan 'vcan0': socket(PF_CAN): Address family not supported by protocol (errno 97; this kernel has no CAN support)
  //   socketcan 'vcan9': no such interface
  //   socketcan 'eth0': not a CAN interface (link type 1)
  //   socketcan 'vcan0': interface is down (ip link set vcan0 up)
  //   socketcan 'vcan0': CAN FD asked for, but the interface is classic CAN (MTU 16)
  //   socketcan 'can0': socket(PF_CAN): Operation not permitted (errno 1; no permission for CAN sockets here)
  static base::Expected<std::unique_ptr<SocketCanPort>> open(const SocketCanConfig& config);

  ~SocketCanPort() override;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // ok; invalid_argument (not hal::is_valid, or FD on a classic port); io_error (bus-off, the
  // interface gone or down, any other failed send); capacity_exceeded (EAGAIN / ENOBUFS: the
  // frame is dropped, never retried -- the next tick's newer frame supersedes it). All but ok
  // count in tx_errors.
  base::Status try_send(const hal::CanFrame& frame) noexcept override;

  // The oldest data frame in the socket's queue, stamped with its kernel receive time: ok; empty
  // (nothing, or kMaxSkippedPerReceive frames read past without a data frame); io_error (bus-off
  // with no data frame, or the socket failed, e.g. the interface went down).
  base::Status try_receive(hal::CanFrame& out) noexcept override;

  hal::CanErrorState error_state() const noexcept override;

  const std::string& interface() const noexcept { return interface_; }
  bool fd() const noexcept { return fd_frames_; }
  // The socket, for poll() by a loop that waits for frames; the port keeps it (do not close).
  int native_handle() const noexcept { return socket_; }
  std::uint32_t error_frames() const noexcept { return error_frames_; }      // error frames read
  std::uint32_t ignored_frames() const noexcept { return ignored_frames_; }  // other frames not passed on

 private:
  SocketCanPort(int socket, std::string interface, bool fd, hal::CanBusState initial) noexcept;

  int socket_;
  std::string interface_;
  bool fd_frames_;
  hal::CanBusState bus_state_;
  std::uint32_t tx_errors_ = 0;
  std::uint32_t kernel_drops_ = 0;          // SO_RXQ_OVFL: cumulative since the socket was opened
  std::uint32_t controller_rx_losses_ = 0;  // CAN_ERR_CRTL_RX_OVERFLOW reports
  std::uint32_t error_frames_ = 0;
  std::uint32_t ignored_frames_ = 0;
};

}  // namespace erm::drivers
