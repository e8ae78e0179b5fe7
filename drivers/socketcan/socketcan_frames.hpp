#pragma once
// The pure half of the SocketCAN driver: no socket, no system call, so the unit tests run it on
// any host (tests/unit/test_socketcan_frames.cpp).
//
// - hal::CanFrame <-> the kernel's struct can_frame (classic) and struct canfd_frame (FD), as
//   <linux/can.h> defines them: can_id carries the identifier with CAN_EFF_FLAG for the 29-bit
//   format; len is the byte count (not the DLC); CANFD_BRS in flags is the bit rate switch.
// - Error frames (CAN_ERR_FLAG, <linux/can/error.h>) -> what they say about the controller's
//   fault-confinement state (hal::CanBusState) and its lost frames.
// - The kernel's receive time stamp (SO_TIMESTAMPNS: CLOCK_REALTIME) -> the project's monotonic
//   time line (CLOCK_MONOTONIC, hal/types/time.hpp).

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstdint>
#include <ctime>
#include <optional>

#include "hal/ports/can_port.hpp"
#include "hal/types/can_frame.hpp"
#include "hal/types/time.hpp"

namespace erm::drivers::socketcan {

// ---- Data frames ------------------------------------------------------------------------------

// The kernel frame that carries `frame`. Precondition: hal::is_valid(frame), and !frame.fd for
// to_can_frame (the caller picks by frame.fd). Bytes past the length are zero, so the same frame
// always puts the same bytes on the socket. to_canfd_frame sets CANFD_FDF (kernels since 6.2
// mark FD frames with it; older ones ignore it) and CANFD_BRS when the frame switches bit rate.
can_frame to_can_frame(const hal::CanFrame& frame) noexcept;
canfd_frame to_canfd_frame(const hal::CanFrame& frame) noexcept;

// The frame a kernel frame carries, or false for what is not a data frame the port passes on:
// error frames (CAN_ERR_FLAG), remote frames (CAN_RTR_FLAG; hal::CanFrame has none), and lengths
// hal::is_valid refuses (a classic length above 8; an FD length that is no DLC's, which a vcan
// can carry from a careless sender but no controller puts on a wire). receive_time is left as
// it was: the port stamps it.
bool from_can_frame(const can_frame& kernel, hal::CanFrame& out) noexcept;
bool from_canfd_frame(const canfd_frame& kernel, hal::CanFrame& out) noexcept;

// ---- Error frames -----------------------------------------------------------------------------

// The error classes the port subscribes to with CAN_RAW_ERR_FILTER: the ones that report the
// controller's fault-confinement state. Not subscribed: CAN_ERR_ACK and CAN_ERR_BUSERROR (one per
// failed transmission or bus error: they flood a bus with no listener or a bad wire, and their
// effect on the state arrives anyway as the CAN_ERR_CRTL passive frame when the error counters
// pass 127), CAN_ERR_PROT / TRX / LOSTARB (diagnostics with no state in hal::CanErrorState).
inline constexpr can_err_mask_t kErrorFrameMask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;

// What one error frame says. The kernel's can_change_state() sends one CAN_ERR_CRTL frame per
// state change, data[1] naming the new state (CAN_ERR_CRTL_ACTIVE, ..._WARNING, ..._PASSIVE) or a
// bare CAN_ERR_BUSOFF; can_restart() sends CAN_ERR_RESTARTED. So the newest frame that names a
// state is the controller's state:
//   CAN_ERR_BUSOFF                                -> bus_off
//   CAN_ERR_CRTL, data[1] RX_PASSIVE or TX_PASSIVE -> error_passive
//   CAN_ERR_CRTL, data[1] ACTIVE, RX_ or TX_WARNING -> error_active (ISO 11898-1 knows no warning
//                                                     state: below 128 errors a node is active)
//   CAN_ERR_RESTARTED                             -> error_active (can_restart() resets to it)
// Frames that name no state (a bare RX/TX overflow report, CAN_ERR_CRTL_UNSPEC) leave it as is.
struct ErrorFrameReport {
  std::optional<hal::CanBusState> bus_state;  // the state the frame reports, if any
  bool controller_rx_overflow = false;        // CAN_ERR_CRTL_RX_OVERFLOW: the controller lost a frame
  bool controller_tx_overflow = false;        // CAN_ERR_CRTL_TX_OVERFLOW: it failed to send one
};

// Precondition: kernel.can_id has CAN_ERR_FLAG (a frame without it reports nothing).
ErrorFrameReport decode_error_frame(const can_frame& kernel) noexcept;

// ---- Receive times ----------------------------------------------------------------------------

// The two clocks read together: realtime_ns is the midpoint of two CLOCK_REALTIME readings taken
// either side of one CLOCK_MONOTONIC reading (monotonic_ns), so the pair's own error is at most
// half the time between the two realtime readings (tens of nanoseconds with the vDSO).
struct ClockPair {
  std::int64_t realtime_ns = 0;   // since 1970-01-01 UTC
  std::int64_t monotonic_ns = 0;  // the project's time line (hal::TimePoint)
};

std::int64_t to_nanoseconds(const timespec& t) noexcept;

// The kernel's receive time `kernel_realtime_ns` (SO_TIMESTAMPNS, CLOCK_REALTIME, stamped when
// the frame reached the socket layer) on the monotonic time line: shifted by the offset between
// the clocks read just after the frame was taken (`now`):
//   receive = kernel_realtime + (now.monotonic - now.realtime).
// The error is the pair's own (above) plus whatever moved CLOCK_REALTIME against CLOCK_MONOTONIC
// between the stamp and `now`: NTP slewing (at most 500 ppm of the frame's age: 25 us for a frame
// 50 ms old) or a step (settimeofday, an NTP step: its whole size). A step backwards would put the
// frame in the future, a step forwards far in the past, so the result is clamped to
// [0, now.monotonic]: a receive time is never after the receive, and a frame dated long ago is one
// the firmware's input timeouts refuse, the safe side.
hal::TimePoint monotonic_receive_time(std::int64_t kernel_realtime_ns, const ClockPair& now) noexcept;

}  // namespace erm::drivers::socketcan
