// The SocketCAN driver's pure half (drivers/socketcan/socketcan_frames.hpp), on any host, no
// socket: hal::CanFrame <-> struct can_frame / canfd_frame for classic, FD, extended, BRS and
// every valid length; the frames the port does not pass on; error frames built by hand as
// <linux/can/error.h> (and the kernel's can_change_state) lay them out, decoded to the bus state;
// the receive-time conversion against hand-computed values; the one-line open error.
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <linux/can/error.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "drivers/socketcan/socketcan_frames.hpp"
#include "drivers/socketcan/socketcan_port.hpp"
#include "hal/types/can_frame.hpp"

using erm::hal::CanBusState;
using erm::hal::CanFrame;
namespace sc = erm::drivers::socketcan;
using namespace std::chrono_literals;

namespace {

CanFrame patterned(std::uint32_t id, bool extended, bool fd, bool brs, std::uint8_t length) {
  CanFrame f;
  f.id = id;
  f.extended_id = extended;
  f.fd = fd;
  f.bit_rate_switch = brs;
  f.length = length;
  for (std::size_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(0xA5 ^ (i * 37 + id));
  return f;
}

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended_id == b.extended_id && a.fd == b.fd && a.bit_rate_switch == b.bit_rate_switch &&
         a.length == b.length && a.data == b.data && a.receive_time == b.receive_time;
}

struct Id {
  std::uint32_t id;
  bool extended;
};
const std::vector<Id> kIds = {{0, false}, {0x123, false}, {0x7FF, false}, {0, true}, {0x7FF, true}, {0x800, true}, {0x123'4567, true}, {0x1FFF'FFFF, true}};

can_frame error_frame(canid_t classes, std::uint8_t controller = 0) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller;
  return f;
}

}  // namespace

TEST_CASE("classic frames round-trip through struct can_frame: every length, standard and extended IDs", "[socketcan]") {
  for (const Id& id : kIds) {
    for (std::uint8_t length = 0; length <= erm::hal::kMaxClassicLength; ++length) {
      INFO("id " << id.id << (id.extended ? " extended" : "") << ", " << int{length} << " bytes");
      const CanFrame sent = patterned(id.id, id.extended, false, false, length);
      REQUIRE(erm::hal::is_valid(sent));
      const can_frame kernel = sc::to_can_frame(sent);
      CHECK(kernel.can_id == (id.extended ? id.id | CAN_EFF_FLAG : id.id));  // no RTR, no ERR flag
      CHECK(kernel.len == length);
      CHECK(kernel.len8_dlc == 0);
      CHECK(std::memcmp(kernel.data, sent.data.data(), length) == 0);
      for (std::size_t i = length; i < CAN_MAX_DLEN; ++i) CHECK(kernel.data[i] == 0);  // same frame, same bytes

      CanFrame got;
      got.receive_time = erm::hal::TimePoint(7s);  // from_can_frame leaves the time to the port
      got.data.fill(0xEE);                         // and clears what the frame does not carry
      REQUIRE(sc::from_can_frame(kernel, got));
      CanFrame expected = sent;
      expected.receive_time = erm::hal::TimePoint(7s);
      CHECK(same_frame(got, expected));
    }
  }
}

TEST_CASE("FD frames round-trip through struct canfd_frame: every FD length, BRS on and off", "[socketcan]") {
  for (const Id& id : kIds) {
    for (std::uint8_t dlc = 0; dlc <= CANFD_MAX_DLC; ++dlc) {
      for (const bool brs : {false, true}) {
        const std::uint8_t length = erm::hal::length_from_dlc(dlc);
        INFO("id " << id.id << (id.extended ? " extended" : "") << ", " << int{length} << " bytes" << (brs ? ", BRS" : ""));
        const CanFrame sent = patterned(id.id, id.extended, true, brs, length);
        REQUIRE(erm::hal::is_valid(sent));
        const canfd_frame kernel = sc::to_canfd_frame(sent);
        CHECK(kernel.can_id == (id.extended ? id.id | CAN_EFF_FLAG : id.id));
        CHECK(kernel.len == length);
        CHECK(kernel.flags == (CANFD_FDF | (brs ? CANFD_BRS : 0)));
        CHECK(std::memcmp(kernel.data, sent.data.data(), length) == 0);
        for (std::size_t i = length; i < CANFD_MAX_DLEN; ++i) CHECK(kernel.data[i] == 0);

        CanFrame got;
        REQUIRE(sc::from_canfd_frame(kernel, got));
        CHECK(same_frame(got, sent));
      }
    }
  }
}

TEST_CASE("FD frames from kernels without CANFD_FDF, and with ESI, are still FD frames", "[socketcan]") {
  canfd_frame kernel = sc::to_canfd_frame(patterned(0x120, false, true, true, 12));
  kernel.flags = CANFD_BRS | CANFD_ESI;  // a kernel before 6.2 sets no FDF; ESI is the sender's state
  CanFrame got;
  REQUIRE(sc::from_canfd_frame(kernel, got));
  CHECK(got.fd);
  CHECK(got.bit_rate_switch);
  CHECK(got.length == 12);
}

TEST_CASE("kernel frames the port does not pass on: error, remote, and lengths no bus carries", "[socketcan]") {
  const CanFrame untouched = patterned(0x55, false, false, false, 3);
  const auto refused_classic = [&](const can_frame& kernel) {
    CanFrame out = untouched;
    const bool passed = sc::from_can_frame(kernel, out);
    return !passed && same_frame(out, untouched);  // refused, and `out` as it was
  };
  const auto refused_fd = [&](const canfd_frame& kernel) {
    CanFrame out = untouched;
    const bool passed = sc::from_canfd_frame(kernel, out);
    return !passed && same_frame(out, untouched);
  };
  CHECK(refused_classic(error_frame(CAN_ERR_BUSOFF)));  // error frames are never data frames
  CHECK(refused_classic(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE)));
  can_frame remote = sc::to_can_frame(patterned(0x110, false, false, false, 0));
  remote.can_id |= CAN_RTR_FLAG;
  CHECK(refused_classic(remote));
  remote.can_id |= CAN_EFF_FLAG;
  CHECK(refused_classic(remote));
  can_frame long_classic = sc::to_can_frame(patterned(0x110, false, false, false, 8));
  long_classic.len = 9;
  CHECK(refused_classic(long_classic));

  canfd_frame fd = sc::to_canfd_frame(patterned(0x110, false, true, false, 12));
  for (const int odd : {9, 13, 63, 65, 255}) {  // no DLC's length, or past 64
    INFO(odd << " bytes");
    canfd_frame bad = fd;
    bad.len = static_cast<std::uint8_t>(odd);
    CHECK(refused_fd(bad));
  }
  canfd_frame fd_error = fd;
  fd_error.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  CHECK(refused_fd(fd_error));
  canfd_frame fd_remote = fd;
  fd_remote.can_id |= CAN_RTR_FLAG;
  CHECK(refused_fd(fd_remote));
}

TEST_CASE("error frames decode to the bus state they report", "[socketcan]") {
  const auto state = [](const can_frame& f) { return sc::decode_error_frame(f).bus_state; };
  // The subscription: the state-reporting classes, not the flooding ones.
  CHECK((sc::kErrorFrameMask & CAN_ERR_BUSOFF) != 0);
  CHECK((sc::kErrorFrameMask & CAN_ERR_CRTL) != 0);
  CHECK((sc::kErrorFrameMask & CAN_ERR_RESTARTED) != 0);
  CHECK((sc::kErrorFrameMask & (CAN_ERR_ACK | CAN_ERR_BUSERROR)) == 0);

  // As can_change_state() builds them: bus-off alone; otherwise CAN_ERR_CRTL with the new state
  // of the side (tx, rx) that changed in data[1].
  CHECK(state(error_frame(CAN_ERR_BUSOFF)) == CanBusState::bus_off);
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE)) == CanBusState::error_passive);
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE)) == CanBusState::error_passive);
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_PASSIVE)) == CanBusState::error_passive);
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING)) == CanBusState::error_active);  // warning is still active
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING)) == CanBusState::error_active);
  CHECK(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE)) == CanBusState::error_active);
  CHECK(state(error_frame(CAN_ERR_RESTARTED)) == CanBusState::error_active);
  // Bus-off outranks whatever else a frame carries (a driver may add the counters' classes).
  CHECK(state(error_frame(CAN_ERR_BUSOFF | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE)) == CanBusState::bus_off);
  CHECK(state(error_frame(CAN_ERR_CRTL | CAN_ERR_RESTARTED, CAN_ERR_CRTL_RX_PASSIVE)) == CanBusState::error_passive);

  // Frames that name no state leave it alone.
  CHECK_FALSE(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_UNSPEC)).has_value());
  CHECK_FALSE(state(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW)).has_value());
  CHECK_FALSE(state(error_frame(CAN_ERR_LOSTARB)).has_value());
  CHECK_FALSE(state(error_frame(CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_BUSERROR)).has_value());
  CHECK_FALSE(state(error_frame(CAN_ERR_TX_TIMEOUT)).has_value());
  // data[1] means something only with CAN_ERR_CRTL.
  CHECK_FALSE(state(error_frame(CAN_ERR_PROT, CAN_ERR_CRTL_TX_PASSIVE)).has_value());
  // A data frame reports nothing.
  CHECK_FALSE(state(sc::to_can_frame(patterned(0x40, false, false, false, 8))).has_value());

  // Frames lost or not sent by the controller.
  const sc::ErrorFrameReport rx = sc::decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));
  CHECK(rx.controller_rx_overflow);
  CHECK_FALSE(rx.controller_tx_overflow);
  const sc::ErrorFrameReport tx = sc::decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_OVERFLOW | CAN_ERR_CRTL_TX_WARNING));
  CHECK(tx.controller_tx_overflow);
  CHECK_FALSE(tx.controller_rx_overflow);
  CHECK(tx.bus_state == CanBusState::error_active);
  CHECK_FALSE(sc::decode_error_frame(error_frame(CAN_ERR_PROT, CAN_ERR_CRTL_RX_OVERFLOW)).controller_rx_overflow);

  // A fault and its recovery, frame by frame, as the port folds them.
  std::optional<CanBusState> now = CanBusState::error_active;
  const auto apply = [&](const can_frame& f) {
    if (const auto s = state(f)) now = s;
    return *now;
  };
  CHECK(apply(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING)) == CanBusState::error_active);
  CHECK(apply(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE)) == CanBusState::error_passive);
  CHECK(apply(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW)) == CanBusState::error_passive);
  CHECK(apply(error_frame(CAN_ERR_BUSOFF)) == CanBusState::bus_off);
  CHECK(apply(error_frame(CAN_ERR_LOSTARB)) == CanBusState::bus_off);
  CHECK(apply(error_frame(CAN_ERR_RESTARTED)) == CanBusState::error_active);
}

TEST_CASE("receive times: the kernel's CLOCK_REALTIME stamp moved onto the monotonic time line", "[socketcan]") {
  // Read at the receive: 2024-04-24 23:06:40.5 UTC on the real-time clock, 1 h of uptime.
  const sc::ClockPair now{1'714'000'000'500'000'000, 3'600'000'000'000};
  // Stamped by the kernel 1.25 ms before: as a timespec, 1'714'000'000 s + 498'750'000 ns.
  const timespec stamp{1'714'000'000, 498'750'000};
  CHECK(sc::to_nanoseconds(stamp) == 1'714'000'000'498'750'000);
  // offset = 3'600'000'000'000 - 1'714'000'000'500'000'000; receive = stamp + offset
  //        = 3'600'000'000'000 - 1'250'000 = 3'599'998'750'000 ns.
  CHECK(sc::monotonic_receive_time(sc::to_nanoseconds(stamp), now).time_since_epoch().count() == 3'599'998'750'000);
  // Received at the very reading: the monotonic reading itself.
  CHECK(sc::monotonic_receive_time(now.realtime_ns, now) == erm::hal::TimePoint(3600s));
  // The real-time clock stepped back 2 s after the stamp: the stamp lies "after" the reading, and
  // is held at the reading (never a receive time after the receive).
  CHECK(sc::monotonic_receive_time(now.realtime_ns + 2'000'000'000, now) == erm::hal::TimePoint(3600s));
  // Stepped forward by more than the uptime: before the time line began, held at its start.
  CHECK(sc::monotonic_receive_time(now.realtime_ns - 4'000'000'000'000, now) == erm::hal::TimePoint{});
}

TEST_CASE("socketcan_error: one line naming the interface, the call and the errno text", "[socketcan]") {
  CHECK(erm::drivers::socketcan_error("vcan0", "socket(PF_CAN)", EAFNOSUPPORT) ==
        "socketcan 'vcan0': socket(PF_CAN): " + std::string(std::strerror(EAFNOSUPPORT)) + " (errno " + std::to_string(EAFNOSUPPORT) +
            "; this kernel has no CAN support)");
  CHECK(erm::drivers::socketcan_error("can0", "socket(PF_CAN)", EPERM) ==
        "socketcan 'can0': socket(PF_CAN): " + std::string(std::strerror(EPERM)) + " (errno " + std::to_string(EPERM) +
            "; no permission for CAN sockets here)");
  CHECK(erm::drivers::socketcan_error("can0", "bind", EADDRINUSE) ==
        "socketcan 'can0': bind: " + std::string(std::strerror(EADDRINUSE)) + " (errno " + std::to_string(EADDRINUSE) + ")");
  // A name from a configuration file is shown escaped: the message stays one line.
  const std::string odd = erm::drivers::socketcan_error("can\n0", "bind", EIO);
  CHECK(odd.find('\n') == std::string::npos);
  CHECK(odd.rfind("socketcan 'can\\n0': bind: ", 0) == 0);
}
