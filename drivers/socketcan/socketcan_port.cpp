#include "drivers/socketcan/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <utility>

#include "drivers/socketcan/socketcan_frames.hpp"
#include "hal/base/message_text.hpp"

namespace erm::drivers {
namespace {

using Opened = base::Expected<std::unique_ptr<SocketCanPort>>;

std::string problem(std::string_view interface, std::string_view what) {
  return "socketcan " + base::quote(interface) + ": " + std::string(what);
}

std::string hex(std::uint32_t value) {
  char text[16];
  (void)std::snprintf(text, sizeof text, "0x%X", value);
  return text;
}

// Closes the socket on every early return of open().
class SocketGuard {
 public:
  explicit SocketGuard(int fd) noexcept : fd_(fd) {}
  ~SocketGuard() {
    if (fd_ >= 0) (void)::close(fd_);
  }
  SocketGuard(const SocketGuard&) = delete;
  SocketGuard& operator=(const SocketGuard&) = delete;
  int get() const noexcept { return fd_; }
  int release() noexcept {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

// Room for the two control messages the socket sends with each frame: SCM_TIMESTAMPNS (struct
// timespec) and SO_RXQ_OVFL (a 32-bit count).
constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

socketcan::ClockPair read_clocks() noexcept {
  timespec before{}, monotonic{}, after{};
  (void)clock_gettime(CLOCK_REALTIME, &before);  // cannot fail for these clocks with valid pointers
  (void)clock_gettime(CLOCK_MONOTONIC, &monotonic);
  (void)clock_gettime(CLOCK_REALTIME, &after);
  const std::int64_t b = socketcan::to_nanoseconds(before);
  const std::int64_t a = socketcan::to_nanoseconds(after);
  return {b + (a - b) / 2, socketcan::to_nanoseconds(monotonic)};
}

// A classic frame is read into the FD buffer and copied out of its first CAN_MTU bytes: the
// kernel lays the two out alike for this (<linux/can.h>).
static_assert(sizeof(can_frame) == CAN_MTU && sizeof(canfd_frame) == CANFD_MTU);
static_assert(offsetof(can_frame, len) == offsetof(canfd_frame, len) && offsetof(can_frame, data) == offsetof(canfd_frame, data));

bool would_block(int error) noexcept { return error == EAGAIN || error == EWOULDBLOCK; }

}  // namespace

std::string socketcan_error(std::string_view interface, std::string_view call, int error) {
  std::string text = std::string(call) + ": " + std::strerror(error) + " (errno " + std::to_string(error);
  if (error == EAFNOSUPPORT || error == EPROTONOSUPPORT) text += "; this kernel has no CAN support";
  if (error == EPERM || error == EACCES) text += "; no permission for CAN sockets here";
  return problem(interface, text + ")");
}

Opened SocketCanPort::open(const SocketCanConfig& config) {
  const std::string& name = config.interface;
  if (name.empty() || name.size() >= IFNAMSIZ || name.find_first_of("/ \t\n\r") != std::string::npos)
    return Opened::failure(problem(name, "not an interface name (1 to " + std::to_string(IFNAMSIZ - 1) + " characters, no '/' or space)"));
  if (config.receive_all && !config.receive_ids.empty())
    return Opened::failure(problem(name, "receive_all and a list of receive IDs: choose one"));
  if (config.receive_ids.size() > CAN_RAW_FILTER_MAX)
    return Opened::failure(problem(name, std::to_string(config.receive_ids.size()) + " receive IDs, at most " +
                                             std::to_string(CAN_RAW_FILTER_MAX) + " (CAN_RAW_FILTER_MAX)"));
  for (const std::uint32_t id : config.receive_ids)
    if (id > hal::kMaxStandardId)
      return Opened::failure(problem(name, "receive ID " + hex(id) + " is not a standard (11-bit) identifier"));

  SocketGuard socket(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (socket.get() < 0) return Opened::failure(socketcan_error(name, "socket(PF_CAN)", errno));
  const int fd = socket.get();

  // The interface: it exists, is CAN, is up, and carries FD frames if they are asked for.
  ifreq request{};
  std::memcpy(request.ifr_name, name.data(), name.size());  // checked above: fits with its NUL
  const auto interface_query = [&](unsigned long call, const char* call_name) -> std::optional<std::string> {
    if (::ioctl(fd, call, &request) == 0) return std::nullopt;
    if (errno == ENODEV) return problem(name, "no such interface");
    return socketcan_error(name, call_name, errno);
  };
  if (auto failed = interface_query(SIOCGIFINDEX, "ioctl(SIOCGIFINDEX)")) return Opened::failure(*failed);
  const int index = request.ifr_ifindex;
  if (auto failed = interface_query(SIOCGIFHWADDR, "ioctl(SIOCGIFHWADDR)")) return Opened::failure(*failed);
  if (request.ifr_hwaddr.sa_family != ARPHRD_CAN)
    return Opened::failure(problem(name, "not a CAN interface (link type " + std::to_string(request.ifr_hwaddr.sa_family) + ")"));
  if (auto failed = interface_query(SIOCGIFMTU, "ioctl(SIOCGIFMTU)")) return Opened::failure(*failed);
  if (config.fd && request.ifr_mtu < static_cast<int>(CANFD_MTU))
    return Opened::failure(problem(name, "CAN FD asked for, but the interface is classic CAN (MTU " + std::to_string(request.ifr_mtu) + ")"));
  if (auto failed = interface_query(SIOCGIFFLAGS, "ioctl(SIOCGIFFLAGS)")) return Opened::failure(*failed);
  if ((request.ifr_flags & IFF_UP) == 0) return Opened::failure(problem(name, "interface is down (ip link set " + base::printable(name) + " up)"));
  // Up without carrier: a CAN driver drops the carrier at bus-off and raises it at the restart.
  const hal::CanBusState initial = (request.ifr_flags & IFF_RUNNING) != 0 ? hal::CanBusState::error_active : hal::CanBusState::bus_off;

  // The options, all before bind, so that no frame passes an unset filter.
  const auto set = [&](int level, int option, const void* value, socklen_t size, const char* option_name) -> std::optional<std::string> {
    if (::setsockopt(fd, level, option, value, size) == 0) return std::nullopt;
    return socketcan_error(name, std::string("setsockopt(") + option_name + ")", errno);
  };
  std::vector<can_filter> filters;
  if (config.receive_all) {
    filters.push_back({0, CAN_RTR_FLAG});  // every frame whose RTR bit is clear: all data frames
  } else {
    for (const std::uint32_t id : config.receive_ids) filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  // An empty list (nullptr, 0) receives no data frame; error frames pass their own filter.
  if (auto failed = set(SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                        static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER"))
    return Opened::failure(*failed);
  const can_err_mask_t error_mask = socketcan::kErrorFrameMask;
  if (auto failed = set(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask, "CAN_RAW_ERR_FILTER")) return Opened::failure(*failed);
  // Loopback on: the host's other sockets (candump, on vcan the simulator) see our frames.
  const int on = 1, off = 0;
  if (auto failed = set(SOL_CAN_RAW, CAN_RAW_LOOPBACK, &on, sizeof on, "CAN_RAW_LOOPBACK")) return Opened::failure(*failed);
  // Our own frames never come back to this socket, to be taken for the peer's.
  if (auto failed = set(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off, "CAN_RAW_RECV_OWN_MSGS")) return Opened::failure(*failed);
  const int fd_frames = config.fd ? 1 : 0;
  if (auto failed = set(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &fd_frames, sizeof fd_frames, "CAN_RAW_FD_FRAMES")) return Opened::failure(*failed);
  if (auto failed = set(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS")) return Opened::failure(*failed);
  if (auto failed = set(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL")) return Opened::failure(*failed);

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = index;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    if (errno == ENODEV) return Opened::failure(problem(name, "not a CAN interface (bind: No such device)"));
    return Opened::failure(socketcan_error(name, "bind", errno));
  }
  return std::unique_ptr<SocketCanPort>(new SocketCanPort(socket.release(), name, config.fd, initial));
}

SocketCanPort::SocketCanPort(int socket, std::string interface, bool fd, hal::CanBusState initial) noexcept
    : socket_(socket), interface_(std::move(interface)), fd_frames_(fd), bus_state_(initial) {}

SocketCanPort::~SocketCanPort() { (void)::close(socket_); }

base::Status SocketCanPort::try_send(const hal::CanFrame& frame) noexcept {
  if (!hal::is_valid(frame) || (frame.fd && !fd_frames_)) {
    ++tx_errors_;
    return base::Status::invalid_argument;
  }
  if (bus_state_ == hal::CanBusState::bus_off) {
    ++tx_errors_;
    return base::Status::io_error;
  }
  // MSG_DONTWAIT (and the socket is non-blocking too): a full transmit path is an answer, never
  // a wait, and the frame is not kept for later.
  ssize_t sent = 0;
  std::size_t size = 0;
  if (frame.fd) {
    const canfd_frame kernel = socketcan::to_canfd_frame(frame);
    size = CANFD_MTU;
    sent = ::send(socket_, &kernel, size, MSG_DONTWAIT);
  } else {
    const can_frame kernel = socketcan::to_can_frame(frame);
    size = CAN_MTU;
    sent = ::send(socket_, &kernel, size, MSG_DONTWAIT);
  }
  if (sent == static_cast<ssize_t>(size)) return base::Status::ok;
  const int error = errno;
  ++tx_errors_;
  if (sent < 0 && (would_block(error) || error == ENOBUFS)) return base::Status::capacity_exceeded;
  return base::Status::io_error;  // ENETDOWN, ENODEV (interface gone), a short write, ...
}

base::Status SocketCanPort::try_receive(hal::CanFrame& out) noexcept {
  // No data frame: empty, or io_error while bus-off (as the state stands after the frames read).
  const auto nothing = [this] { return bus_state_ == hal::CanBusState::bus_off ? base::Status::io_error : base::Status::empty; };
  // Each `continue` below skips one frame.
  for (int taken = 0; taken < kMaxSkippedPerReceive; ++taken) {
    // The larger of the two frame types; a classic frame fills CAN_MTU of it.
    canfd_frame buffer{};
    alignas(cmsghdr) std::array<unsigned char, kControlBytes> control{};
    iovec data{&buffer, sizeof buffer};
    msghdr message{};
    message.msg_iov = &data;
    message.msg_iovlen = 1;
    message.msg_control = control.data();
    message.msg_controllen = control.size();
    const ssize_t received = ::recvmsg(socket_, &message, MSG_DONTWAIT);
    if (received < 0) {
      if (would_block(errno)) return nothing();
      if (errno == EINTR) continue;
      return base::Status::io_error;  // ENETDOWN, ENODEV: the interface went down or away
    }
    const socketcan::ClockPair now = read_clocks();

    std::optional<std::int64_t> stamp;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec t{};
        std::memcpy(&t, CMSG_DATA(c), sizeof t);
        stamp = socketcan::to_nanoseconds(t);
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::memcpy(&kernel_drops_, CMSG_DATA(c), sizeof kernel_drops_);
      }
    }

    // Our own frame (MSG_CONFIRM): RECV_OWN_MSGS is off, so the kernel should never send one.
    if ((message.msg_flags & MSG_CONFIRM) != 0) {
      ++ignored_frames_;
      continue;
    }
    bool passed = false;
    if (received == static_cast<ssize_t>(CAN_MTU)) {
      can_frame classic{};
      std::memcpy(&classic, &buffer, CAN_MTU);
      if ((classic.can_id & CAN_ERR_FLAG) != 0) {
        ++error_frames_;
        const socketcan::ErrorFrameReport report = socketcan::decode_error_frame(classic);
        if (report.bus_state) bus_state_ = *report.bus_state;
        if (report.controller_rx_overflow) ++controller_rx_losses_;
        if (report.controller_tx_overflow) ++tx_errors_;
        continue;
      }
      passed = socketcan::from_can_frame(classic, out);
    } else if (received == static_cast<ssize_t>(CANFD_MTU)) {
      passed = socketcan::from_canfd_frame(buffer, out);
    }
    if (!passed) {  // a remote frame, an odd length or size
      ++ignored_frames_;
      continue;
    }
    out.receive_time = stamp ? socketcan::monotonic_receive_time(*stamp, now) : hal::TimePoint(hal::Duration(now.monotonic_ns));
    return base::Status::ok;
  }
  return nothing();  // the budget is spent; the rest is read on the next call
}

hal::CanErrorState SocketCanPort::error_state() const noexcept {
  hal::CanErrorState state;
  state.bus_state = bus_state_;
  state.tx_errors = tx_errors_;
  state.rx_overruns = kernel_drops_ + controller_rx_losses_;
  return state;
}

}  // namespace erm::drivers
