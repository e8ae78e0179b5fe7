#include "drivers/socketcan/socketcan_frames.hpp"

#include <linux/can/error.h>

#include <algorithm>
#include <cstring>

namespace erm::drivers::socketcan {
namespace {

constexpr std::int64_t kNanosPerSecond = 1'000'000'000;

canid_t kernel_id(const hal::CanFrame& frame) noexcept {
  return frame.extended_id ? (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG : frame.id & CAN_SFF_MASK;
}

// The identifier fields of a kernel frame; false for error and remote frames.
bool take_id(canid_t can_id, hal::CanFrame& out) noexcept {
  if ((can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) != 0) return false;
  out.extended_id = (can_id & CAN_EFF_FLAG) != 0;
  out.id = can_id & (out.extended_id ? CAN_EFF_MASK : CAN_SFF_MASK);
  return true;
}

void take_data(const std::uint8_t* data, std::uint8_t length, hal::CanFrame& out) noexcept {
  out.length = length;
  std::memcpy(out.data.data(), data, length);
  std::fill(out.data.begin() + length, out.data.end(), std::uint8_t{0});
}

}  // namespace

can_frame to_can_frame(const hal::CanFrame& frame) noexcept {
  can_frame kernel{};
  kernel.can_id = kernel_id(frame);
  kernel.len = std::min(frame.length, hal::kMaxClassicLength);
  std::memcpy(kernel.data, frame.data.data(), kernel.len);
  return kernel;
}

canfd_frame to_canfd_frame(const hal::CanFrame& frame) noexcept {
  canfd_frame kernel{};
  kernel.can_id = kernel_id(frame);
  kernel.len = std::min(frame.length, hal::kMaxFdLength);
  kernel.flags = static_cast<std::uint8_t>(CANFD_FDF | (frame.bit_rate_switch ? CANFD_BRS : 0));
  std::memcpy(kernel.data, frame.data.data(), kernel.len);
  return kernel;
}

bool from_can_frame(const can_frame& kernel, hal::CanFrame& out) noexcept {
  if (kernel.len > hal::kMaxClassicLength) return false;
  hal::CanFrame frame;
  if (!take_id(kernel.can_id, frame)) return false;
  take_data(kernel.data, kernel.len, frame);
  frame.receive_time = out.receive_time;
  out = frame;
  return true;
}

bool from_canfd_frame(const canfd_frame& kernel, hal::CanFrame& out) noexcept {
  if (kernel.len > hal::kMaxFdLength) return false;
  hal::CanFrame frame;
  if (!take_id(kernel.can_id, frame)) return false;
  frame.fd = true;
  frame.bit_rate_switch = (kernel.flags & CANFD_BRS) != 0;
  take_data(kernel.data, kernel.len, frame);
  if (!hal::is_valid(frame)) return false;  // an FD length that is no DLC's (9, 13, ...)
  frame.receive_time = out.receive_time;
  out = frame;
  return true;
}

ErrorFrameReport decode_error_frame(const can_frame& kernel) noexcept {
  ErrorFrameReport report;
  if ((kernel.can_id & CAN_ERR_FLAG) == 0) return report;
  const canid_t classes = kernel.can_id & CAN_ERR_MASK;
  // data[1] is only meaningful with CAN_ERR_CRTL (and the frame is CAN_ERR_DLC = 8 bytes long).
  const std::uint8_t controller = (classes & CAN_ERR_CRTL) != 0 && kernel.len > 1 ? kernel.data[1] : std::uint8_t{0};
  report.controller_rx_overflow = (controller & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
  report.controller_tx_overflow = (controller & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
  if ((classes & CAN_ERR_BUSOFF) != 0) {
    report.bus_state = hal::CanBusState::bus_off;
  } else if ((controller & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
    report.bus_state = hal::CanBusState::error_passive;
  } else if ((controller & (CAN_ERR_CRTL_ACTIVE | CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0 ||
             (classes & CAN_ERR_RESTARTED) != 0) {
    report.bus_state = hal::CanBusState::error_active;
  }
  return report;
}

std::int64_t to_nanoseconds(const timespec& t) noexcept {
  return static_cast<std::int64_t>(t.tv_sec) * kNanosPerSecond + static_cast<std::int64_t>(t.tv_nsec);
}

hal::TimePoint monotonic_receive_time(std::int64_t kernel_realtime_ns, const ClockPair& now) noexcept {
  // Both terms are below 2^62 for the next centuries: the difference cannot overflow.
  const std::int64_t offset = now.monotonic_ns - now.realtime_ns;
  const std::int64_t receive = kernel_realtime_ns + offset;
  return hal::TimePoint(hal::Duration(std::max<std::int64_t>(0, std::min(receive, now.monotonic_ns))));
}

}  // namespace erm::drivers::socketcan
