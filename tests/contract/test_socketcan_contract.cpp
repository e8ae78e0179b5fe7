// The SocketCAN driver (drivers/socketcan) on a real CAN interface: the hal::CanPort contract
// (tests/contract/can_port_contract.hpp) on two sockets of one interface, classic and FD, and
// what a kernel socket adds (receive filters, error frames, the receiver's own overflow count,
// other sockets seeing our frames); and its start-up errors.
//
// Where this runs: the tests that need a socket take the interface from ERM_VCAN_IFACE (e.g.
// vcan0, set by the VM harness of issue 20; the interface must be up and quiet: no other traffic
// during the run). Without it, or on a kernel without CAN (these build machines: socket(PF_CAN)
// fails), each says why with WARN and returns: nothing is pretended. What runs everywhere: the
// open() errors that come before the socket or from its absence.
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/clock/posix_clock.hpp"
#include "drivers/socketcan/socketcan_port.hpp"
#include "tests/contract/can_port_contract.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using erm::base::Status;
using erm::contract::CanPortFixture;
using erm::drivers::SocketCanConfig;
using erm::drivers::SocketCanPort;
using erm::hal::CanBusState;
using erm::hal::CanFrame;
using namespace std::chrono_literals;

namespace {

// The interface the VM harness names, or nullopt.
std::optional<std::string> vcan_interface() {
  const char* name = std::getenv("ERM_VCAN_IFACE");
  if (name == nullptr || *name == '\0') return std::nullopt;
  return std::string(name);
}

// The errno of socket(PF_CAN, SOCK_RAW, CAN_RAW) on this kernel, 0 if it works.
int can_socket_errno() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return errno;
  (void)::close(fd);
  return 0;
}

// The port open() gives, or the WARN that says why there is none (nullptr).
std::unique_ptr<SocketCanPort> open_or_warn(const SocketCanConfig& config, const char* what) {
  auto opened = SocketCanPort::open(config);
  if (!opened.ok()) {
    WARN(what << " not run: " << opened.error());
    return nullptr;
  }
  return std::move(opened).take();
}

// Two ports on one interface, receiving every data frame: sender() sends, receiver() receives,
// each on its own socket. CAN_RAW_LOOPBACK hands each socket's frames to the other, and
// CAN_RAW_RECV_OWN_MSGS off keeps them from its own queue: the loopback bus's two nodes.
class SocketCanFixture final : public CanPortFixture {
 public:
  // The fixture, or nullptr with `reason` set.
  static std::unique_ptr<SocketCanFixture> open(const std::string& interface, bool fd, std::string& reason) {
    SocketCanConfig config;
    config.interface = interface;
    config.receive_all = true;  // the clauses use extended IDs and IDs 0x100..0x6FF: more than 512 filters
    config.fd = fd;
    auto a = SocketCanPort::open(config);
    if (!a.ok()) {
      reason = a.error();
      return nullptr;
    }
    auto b = SocketCanPort::open(config);
    if (!b.ok()) {
      reason = b.error();
      return nullptr;
    }
    return std::unique_ptr<SocketCanFixture>(new SocketCanFixture(std::move(a).take(), std::move(b).take(), fd));
  }

  erm::hal::CanPort& sender() override { return *a_; }
  erm::hal::CanPort& receiver() override { return *b_; }
  SocketCanPort& socket_a() { return *a_; }
  SocketCanPort& socket_b() { return *b_; }
  erm::hal::TimePoint now() const override { return clock_.now(); }  // CLOCK_MONOTONIC, the ports' time line

  // On vcan a frame is in the other socket's queue when send() returns (the loopback runs in
  // the sender's softirq); 2 ms is margin for a loaded VM. No allocation (the contract's
  // allocation clause runs this).
  void let_frames_arrive() override { std::this_thread::sleep_for(2ms); }

  bool carries_fd() const override { return fd_; }

  // What a socket has instead of a queue bound: the receiving socket's buffer (SO_RCVBUF,
  // rmem_default, about 200 frames by default) -- and a sender is never refused because of it:
  // the kernel drops the frame at the full receiver and counts it there (SO_RXQ_OVFL). So no
  // number makes "a send beyond it must be refused" true; this one is what the allocation
  // clause sends in its refusing-path burst, well inside the default buffer. The full-queue
  // clause cannot hold on a socket (see the test below).
  std::size_t queue_bound() const override { return 64; }

 private:
  SocketCanFixture(std::unique_ptr<SocketCanPort> a, std::unique_ptr<SocketCanPort> b, bool fd)
      : a_(std::move(a)), b_(std::move(b)), fd_(fd) {}

  std::unique_ptr<SocketCanPort> a_;
  std::unique_ptr<SocketCanPort> b_;
  bool fd_;
  erm::drivers::PosixClock clock_;
};

// The contract clause that a socket cannot keep, and the first line by which it fails: the
// sender's send succeeds whatever the receiver's queue holds, as on a wire.
constexpr const char* kFullQueueClause = "a full queue refuses with capacity_exceeded, counted";
constexpr const char* kFullQueueVerdict = "none refused: the queue is not bounded";

void check_contract_on(const std::string& interface, bool fd) {
  for (const auto& clause : erm::contract::can_port_clauses()) {
    INFO(clause.name);
    std::string reason;
    // Fresh sockets for each clause. The caller's first open succeeded: a failure now is a fault.
    const auto fixture = SocketCanFixture::open(interface, fd, reason);
    REQUIRE(fixture != nullptr);
    const std::string verdict = clause.check(*fixture);
    if (std::string(clause.name) == kFullQueueClause) {
      // Not kept, by the nature of a bus: the test pins how it fails, so a kernel that behaves
      // otherwise shows up here; "a full receive queue ..." below tests what holds instead.
      CHECK_THAT(verdict, Contains(kFullQueueVerdict));
    } else {
      CHECK(verdict == "");
    }
  }
}

// A third socket on the interface, outside the driver: candump's view (it receives what the
// ports send), and a source of frames the driver cannot send (remote frames, error frames, as
// a controller's driver would put them in the queue).
class RawSocket {
 public:
  explicit RawSocket(const std::string& interface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    REQUIRE(fd_ >= 0);
    const int on = 1;
    REQUIRE(::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) == 0);
    const can_err_mask_t none = 0;
    REQUIRE(::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &none, sizeof none) == 0);
    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
    REQUIRE(address.can_ifindex > 0);
    REQUIRE(::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  }
  ~RawSocket() { (void)::close(fd_); }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  void send(const can_frame& frame) { REQUIRE(::send(fd_, &frame, CAN_MTU, 0) == static_cast<ssize_t>(CAN_MTU)); }

  // Every frame waiting (classic or FD) as (can_id, len).
  std::vector<std::pair<canid_t, std::uint8_t>> drain() {
    std::vector<std::pair<canid_t, std::uint8_t>> got;
    canfd_frame f{};
    while (::recv(fd_, &f, sizeof f, MSG_DONTWAIT) > 0) got.emplace_back(f.can_id, f.len);
    return got;
  }

 private:
  int fd_ = -1;
};

can_frame data_frame(canid_t id, std::uint8_t length = 2) {
  can_frame f{};
  f.can_id = id;
  f.len = length;
  f.data[0] = 0x5A;
  return f;
}

can_frame error_frame(canid_t classes, std::uint8_t controller = 0) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller;
  return f;
}

CanFrame numbered(std::uint32_t n) {
  CanFrame f;
  f.id = 0x200;
  f.length = 2;
  f.data[0] = static_cast<std::uint8_t>(n & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(n >> 8);
  return f;
}

std::uint32_t number_of(const CanFrame& f) { return f.data[0] | static_cast<std::uint32_t>(f.data[1]) << 8; }

}  // namespace

// ---- Everywhere: start-up errors ------------------------------------------------------------

TEST_CASE("SocketCanPort::open of a missing interface fails with one line naming it", "[socketcan]") {
  const auto opened = SocketCanPort::open({"ermnone0", {}, false, false});
  REQUIRE_FALSE(opened.ok());
  INFO(opened.error());
  CHECK_THAT(opened.error(), StartsWith("socketcan 'ermnone0': "));
  CHECK(opened.error().find('\n') == std::string::npos);
  const int no_can = can_socket_errno();
  if (no_can == 0) {
    CHECK(opened.error() == "socketcan 'ermnone0': no such interface");
  } else {
    // This kernel stops open() at its first step: the socket.
    CHECK(opened.error() == erm::drivers::socketcan_error("ermnone0", "socket(PF_CAN)", no_can));
  }
}

TEST_CASE("SocketCanPort::open on a kernel without CAN says so, naming the interface", "[socketcan]") {
  const int no_can = can_socket_errno();
  if (no_can == 0) {
    WARN("this kernel has CAN sockets: the no-CAN message is tested on hosts without them");
    return;
  }
  const auto opened = SocketCanPort::open({"vcan0", {0x110}, false, false});
  REQUIRE_FALSE(opened.ok());
  CHECK(opened.error() == erm::drivers::socketcan_error("vcan0", "socket(PF_CAN)", no_can));
  if (no_can == EAFNOSUPPORT)
    CHECK_THAT(opened.error(), StartsWith("socketcan 'vcan0': socket(PF_CAN): ") && Contains("this kernel has no CAN support"));
}

TEST_CASE("SocketCanPort::open refuses a configuration it cannot honour, before any socket", "[socketcan]") {
  const auto error_of = [](const SocketCanConfig& config) {
    const auto opened = SocketCanPort::open(config);
    REQUIRE_FALSE(opened.ok());
    return opened.error();
  };
  CHECK(error_of({"", {}, false, false}) == "socketcan '': not an interface name (1 to 15 characters, no '/' or space)");
  CHECK_THAT(error_of({"vcan0123456789ab", {}, false, false}), StartsWith("socketcan 'vcan0123456789ab': not an interface name"));
  CHECK_THAT(error_of({"vcan/0", {}, false, false}), StartsWith("socketcan 'vcan/0': not an interface name"));
  CHECK(error_of({"vcan0", {0x110, 0x800}, false, false}) == "socketcan 'vcan0': receive ID 0x800 is not a standard (11-bit) identifier");
  CHECK(error_of({"vcan0", {0x110}, true, false}) == "socketcan 'vcan0': receive_all and a list of receive IDs: choose one");
  CHECK(error_of({"vcan0", std::vector<std::uint32_t>(513, 0x110), false, false}) ==
        "socketcan 'vcan0': 513 receive IDs, at most 512 (CAN_RAW_FILTER_MAX)");
}

TEST_CASE("SocketCanPort::open refuses an interface that is not CAN", "[socketcan][vcan]") {
  if (const int no_can = can_socket_errno(); no_can != 0) {
    WARN("not run: this kernel has no CAN sockets (" << std::strerror(no_can) << ")");
    return;
  }
  const auto opened = SocketCanPort::open({"lo", {}, false, false});
  REQUIRE_FALSE(opened.ok());
  CHECK_THAT(opened.error(), StartsWith("socketcan 'lo': not a CAN interface"));
}

// ---- On ERM_VCAN_IFACE: the contract ----------------------------------------------------------

TEST_CASE("the SocketCAN port keeps the CanPort contract on ERM_VCAN_IFACE, classic CAN", "[contract][can][socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("SocketCAN contract not run: ERM_VCAN_IFACE is not set (no CAN interface on this host; the VM of issue 20 sets it)");
    return;
  }
  std::string reason;
  if (SocketCanFixture::open(*interface, false, reason) == nullptr) {
    WARN("SocketCAN contract not run: " << reason);
    return;
  }
  check_contract_on(*interface, false);
}

TEST_CASE("the SocketCAN port keeps the CanPort contract on ERM_VCAN_IFACE, CAN FD", "[contract][can][socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("SocketCAN FD contract not run: ERM_VCAN_IFACE is not set");
    return;
  }
  std::string reason;
  if (SocketCanFixture::open(*interface, true, reason) == nullptr) {
    WARN("SocketCAN FD contract not run: " << reason << " (an FD vcan: ip link set " << *interface << " mtu 72)");
    return;
  }
  check_contract_on(*interface, true);
}

// ---- On ERM_VCAN_IFACE: what a socket adds ----------------------------------------------------

TEST_CASE("SocketCAN: a full receive queue drops at the receiver, counted in its rx_overruns; the sender goes on", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  std::string reason;
  const auto fx = SocketCanFixture::open(*interface, false, reason);
  if (fx == nullptr) {
    WARN("not run: " << reason);
    return;
  }
  // A small receive buffer (the kernel doubles the request and keeps a floor), so a few hundred
  // frames overflow it whatever rmem_default is.
  const int bytes = 4096;
  REQUIRE(::setsockopt(fx->socket_b().native_handle(), SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes) == 0);
  constexpr std::uint32_t kFlood = 600;
  std::uint32_t accepted = 0;
  for (std::uint32_t n = 0; n < kFlood; ++n) {
    const Status s = fx->sender().try_send(numbered(n));
    if (s == Status::ok) ++accepted;
    else CHECK(s == Status::capacity_exceeded);  // only the host's own transmit path may refuse
    if (n % 50 == 49) fx->let_frames_arrive();
  }
  fx->let_frames_arrive();
  CanFrame out;
  std::uint32_t received = 0, last = 0;
  while (fx->receiver().try_receive(out) == Status::ok) {
    if (received > 0) CHECK(number_of(out) > last);  // in order, the oldest kept
    last = number_of(out);
    ++received;
  }
  INFO(accepted << " accepted, " << received << " received");
  REQUIRE(received > 0);
  CHECK(received < accepted);  // the buffer overflowed
  // The drop count comes with the next frame queued after the drops.
  REQUIRE(fx->sender().try_send(numbered(kFlood)) == Status::ok);
  fx->let_frames_arrive();
  REQUIRE(fx->receiver().try_receive(out) == Status::ok);
  CHECK(number_of(out) == kFlood);
  CHECK(fx->receiver().error_state().rx_overruns == accepted - received);
  CHECK(fx->sender().error_state().rx_overruns == 0);
  CHECK(fx->sender().error_state().tx_errors == kFlood - accepted);
}

TEST_CASE("SocketCAN: the kernel filter passes exactly the consumed IDs as standard data frames", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  const auto node = open_or_warn({*interface, {0x110, 0x130}, false, false}, "SocketCAN filter test");
  if (node == nullptr) return;
  const auto deaf = open_or_warn({*interface, {}, false, false}, "SocketCAN filter test");
  REQUIRE(deaf != nullptr);
  RawSocket bus(*interface);
  for (const canid_t id : {canid_t{0x110}, canid_t{0x111}, canid_t{0x130}, canid_t{0x110} | CAN_EFF_FLAG, canid_t{0x110} | CAN_RTR_FLAG,
                           canid_t{0x130}, canid_t{0x7FF}})
    bus.send(data_frame(id));
  std::this_thread::sleep_for(2ms);
  CanFrame out;
  std::vector<std::uint32_t> got;
  while (node->try_receive(out) == Status::ok) {
    CHECK_FALSE(out.extended_id);
    got.push_back(out.id);
  }
  CHECK(got == std::vector<std::uint32_t>{0x110, 0x130, 0x130});
  CHECK(node->ignored_frames() == 0);  // the kernel kept the rest away, not the port
  CHECK(deaf->try_receive(out) == Status::empty);
}

TEST_CASE("SocketCAN: error frames set the bus state, are never data, and bus-off stops sending", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  // The node consumes nothing: error frames pass their own filter (CAN_RAW_ERR_FILTER).
  const auto node = open_or_warn({*interface, {}, false, false}, "SocketCAN error-frame test");
  if (node == nullptr) return;
  const auto peer = open_or_warn({*interface, {}, true, false}, "SocketCAN error-frame test");
  REQUIRE(peer != nullptr);
  // A vcan has no controller: a raw socket puts the error frames a CAN driver would send on the
  // interface (as cansend can), and every other socket with a matching error filter gets them.
  RawSocket controller(*interface);
  const auto settle = [&] {
    std::this_thread::sleep_for(2ms);
    CanFrame out;
    return node->try_receive(out);
  };

  CHECK(node->error_state().bus_state == CanBusState::error_active);
  controller.send(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  CHECK(settle() == Status::empty);  // read, and not returned as a frame
  CHECK(node->error_state().bus_state == CanBusState::error_passive);
  CHECK(node->try_send(numbered(1)) == Status::ok);  // passive still sends

  controller.send(error_frame(CAN_ERR_BUSOFF));
  CHECK(settle() == Status::io_error);  // bus-off, nothing to read
  CHECK(node->error_state().bus_state == CanBusState::bus_off);
  const std::uint32_t tx_errors = node->error_state().tx_errors;
  CHECK(node->try_send(numbered(2)) == Status::io_error);
  CHECK(node->error_state().tx_errors == tx_errors + 1);
  std::this_thread::sleep_for(2ms);
  CanFrame out;
  REQUIRE(peer->try_receive(out) == Status::ok);
  CHECK(number_of(out) == 1);  // the passive node's frame arrived; the bus-off node's did not:
  // next in the peer's queue is the bus-off frame, which it hears too (one interface, one
  // controller), and then nothing: io_error, not a frame.
  CHECK(peer->try_receive(out) == Status::io_error);
  CHECK(peer->error_state().bus_state == CanBusState::bus_off);

  controller.send(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));  // names no state
  controller.send(error_frame(CAN_ERR_RESTARTED));
  CHECK(settle() == Status::empty);
  CHECK(node->error_state().bus_state == CanBusState::error_active);
  CHECK(node->error_state().rx_overruns == 1);  // the controller's lost frame
  CHECK(node->try_send(numbered(3)) == Status::ok);
  CHECK(node->error_frames() == 4);
}

TEST_CASE("SocketCAN: a flood of error frames costs a bounded read per call", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  const auto node = open_or_warn({*interface, {0x110}, false, false}, "SocketCAN error-flood test");
  if (node == nullptr) return;
  RawSocket controller(*interface);
  const int flood = 3 * SocketCanPort::kMaxSkippedPerReceive;
  for (int k = 0; k < flood; ++k) controller.send(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING));
  controller.send(data_frame(0x110));
  std::this_thread::sleep_for(2ms);
  CanFrame out;
  int calls = 0;
  Status s = Status::empty;
  while (calls < 10 && (s = node->try_receive(out)) == Status::empty) ++calls;
  CHECK(s == Status::ok);
  CHECK(out.id == 0x110);
  CHECK(calls == flood / SocketCanPort::kMaxSkippedPerReceive);  // each empty call read past 16
  CHECK(node->error_frames() == static_cast<std::uint32_t>(flood));
}

TEST_CASE("SocketCAN: other sockets on the host see the port's frames (CAN_RAW_LOOPBACK)", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  const auto node = open_or_warn({*interface, {}, false, false}, "SocketCAN loopback test");
  if (node == nullptr) return;
  RawSocket candump(*interface);
  CanFrame f = numbered(5);
  f.id = 0x120;
  REQUIRE(node->try_send(f) == Status::ok);
  f.id = 0x1234'5678;
  f.extended_id = true;
  REQUIRE(node->try_send(f) == Status::ok);
  std::this_thread::sleep_for(2ms);
  CHECK(candump.drain() == std::vector<std::pair<canid_t, std::uint8_t>>{{0x120, 2}, {0x1234'5678 | CAN_EFF_FLAG, 2}});
}

TEST_CASE("SocketCAN: a classic port never receives FD frames, an FD port receives both", "[socketcan][vcan]") {
  const auto interface = vcan_interface();
  if (!interface) {
    WARN("not run: ERM_VCAN_IFACE is not set");
    return;
  }
  const auto fd_node = open_or_warn({*interface, {}, true, true}, "SocketCAN FD/classic test");
  if (fd_node == nullptr) return;
  const auto classic = open_or_warn({*interface, {}, true, false}, "SocketCAN FD/classic test");
  REQUIRE(classic != nullptr);
  const auto fd_peer = open_or_warn({*interface, {}, true, true}, "SocketCAN FD/classic test");
  REQUIRE(fd_peer != nullptr);
  CanFrame fd = numbered(1);
  fd.fd = true;
  fd.bit_rate_switch = true;
  fd.length = 48;
  REQUIRE(fd_node->try_send(fd) == Status::ok);
  REQUIRE(fd_node->try_send(numbered(2)) == Status::ok);
  CHECK(classic->try_send(fd) == Status::invalid_argument);
  std::this_thread::sleep_for(2ms);
  CanFrame out;
  REQUIRE(classic->try_receive(out) == Status::ok);
  CHECK((!out.fd && number_of(out) == 2));
  CHECK(classic->try_receive(out) == Status::empty);
  REQUIRE(fd_peer->try_receive(out) == Status::ok);
  CHECK((out.fd && out.bit_rate_switch && out.length == 48 && number_of(out) == 1));
  REQUIRE(fd_peer->try_receive(out) == Status::ok);
  CHECK((!out.fd && number_of(out) == 2));
}
