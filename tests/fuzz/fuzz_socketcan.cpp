// libFuzzer target for the SocketCAN driver's pure half (drivers/socketcan/socketcan_frames.hpp):
// the kernel frames a CAN socket hands over come from the bus, and a vcan carries whatever a
// careless sender wrote. Whatever their bytes (any can_id flags, any len, any FD flags),
// from_can_frame / from_canfd_frame must not crash, read out of bounds or hit undefined
// behaviour; a frame they pass on is one hal::is_valid accepts, carries the kernel frame's
// identifier and first len bytes (zeros after them), keeps the caller's receive_time, and goes
// back to the kernel frame it came from; error and remote frames are never passed on. The error
// frame decoder follows the table in the header. In the other direction every valid hal frame
// goes to the kernel and back unchanged. The receive-time conversion stays within [0, now] for
// clock readings of the range the header assumes (below 2^62 ns).
//
// The first input byte picks a mode:
//   bit 0 = 0  kernel -> hal: bit 1 picks struct canfd_frame (else can_frame); the rest is the
//              struct's bytes as the kernel lays them out (can_id u32, len, flags, res0, res1,
//              data), zero-padded.
//   bit 0 = 1  hal -> kernel: the rest is {id u32, flags u8 (bit 0 extended, 1 FD, 2 bit rate
//              switch), length u8, 64 data bytes}.
//   Either way 24 more bytes, if there, are a kernel time stamp and a clock pair (3 x u64,
//   taken mod 2^62) for monotonic_receive_time.
// Seeds (corpus_socketcan/): real frames of the erm messages (classic, FD), error frames the
// kernel sends (bus-off, passive, warning, restarted, overflow), remote frames, bad lengths.

#include <linux/can.h>
#include <linux/can/error.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/socketcan/socketcan_frames.hpp"
#include "hal/types/can_frame.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm;
using namespace erm::drivers::socketcan;
using erm::fuzz::Bytes;

const hal::TimePoint kStamp{hal::Duration{123456789}};

bool same(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.extended_id == b.extended_id && a.fd == b.fd && a.bit_rate_switch == b.bit_rate_switch &&
         a.length == b.length && a.data == b.data && a.receive_time == b.receive_time;
}

template <class Kernel>
void check_passed_on(const Kernel& k, const hal::CanFrame& out, bool fd) {
  ERM_FUZZ_CHECK(hal::is_valid(out) && out.fd == fd && out.receive_time == kStamp);
  ERM_FUZZ_CHECK((k.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) == 0);
  ERM_FUZZ_CHECK(out.extended_id == ((k.can_id & CAN_EFF_FLAG) != 0));
  ERM_FUZZ_CHECK(out.id == (k.can_id & (out.extended_id ? CAN_EFF_MASK : CAN_SFF_MASK)));
  ERM_FUZZ_CHECK(out.length == k.len && std::equal(out.data.begin(), out.data.begin() + out.length, k.data));
  ERM_FUZZ_CHECK(std::all_of(out.data.begin() + out.length, out.data.end(), [](std::uint8_t b) { return b == 0; }));
}

void kernel_to_hal(bool fd, Bytes& in) {
  hal::CanFrame out;
  out.receive_time = kStamp;
  if (!fd) {
    can_frame k;
    in.copy(reinterpret_cast<std::uint8_t*>(&k), sizeof k);
    const bool passed = from_can_frame(k, out);
    ERM_FUZZ_CHECK(passed == ((k.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) == 0 && k.len <= CAN_MAX_DLEN));
    if (passed) {
      check_passed_on(k, out, false);
      const can_frame back = to_can_frame(out);
      ERM_FUZZ_CHECK(back.can_id == (out.extended_id ? (out.id | CAN_EFF_FLAG) : out.id) && back.len == k.len);
      ERM_FUZZ_CHECK(std::memcmp(back.data, k.data, k.len) == 0);
    }
    // What an error frame says (the table in socketcan_frames.hpp).
    const ErrorFrameReport report = decode_error_frame(k);
    if ((k.can_id & CAN_ERR_FLAG) == 0) {
      ERM_FUZZ_CHECK(!report.bus_state && !report.controller_rx_overflow && !report.controller_tx_overflow);
    } else {
      const canid_t classes = k.can_id & CAN_ERR_MASK;
      const std::uint8_t ctrl = (classes & CAN_ERR_CRTL) != 0 && k.len > 1 ? k.data[1] : 0;
      ERM_FUZZ_CHECK(report.controller_rx_overflow == ((ctrl & CAN_ERR_CRTL_RX_OVERFLOW) != 0));
      ERM_FUZZ_CHECK(report.controller_tx_overflow == ((ctrl & CAN_ERR_CRTL_TX_OVERFLOW) != 0));
      if ((classes & CAN_ERR_BUSOFF) != 0) {
        ERM_FUZZ_CHECK(report.bus_state == hal::CanBusState::bus_off);
      } else if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
        ERM_FUZZ_CHECK(report.bus_state == hal::CanBusState::error_passive);
      } else if ((ctrl & (CAN_ERR_CRTL_ACTIVE | CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0 ||
                 (classes & CAN_ERR_RESTARTED) != 0) {
        ERM_FUZZ_CHECK(report.bus_state == hal::CanBusState::error_active);
      } else {
        ERM_FUZZ_CHECK(!report.bus_state);
      }
    }
  } else {
    canfd_frame k;
    in.copy(reinterpret_cast<std::uint8_t*>(&k), sizeof k);
    const bool passed = from_canfd_frame(k, out);
    const bool dlc_length = k.len <= CANFD_MAX_DLEN && hal::length_from_dlc(hal::dlc_from_length(k.len)) == k.len;
    ERM_FUZZ_CHECK(passed == ((k.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) == 0 && dlc_length));
    if (passed) {
      check_passed_on(k, out, true);
      ERM_FUZZ_CHECK(out.bit_rate_switch == ((k.flags & CANFD_BRS) != 0));
      const canfd_frame back = to_canfd_frame(out);
      ERM_FUZZ_CHECK(back.can_id == (out.extended_id ? (out.id | CAN_EFF_FLAG) : out.id) && back.len == k.len);
      ERM_FUZZ_CHECK(back.flags == (CANFD_FDF | (out.bit_rate_switch ? CANFD_BRS : 0)));
      ERM_FUZZ_CHECK(std::memcmp(back.data, k.data, k.len) == 0);
    }
  }
}

void hal_to_kernel(Bytes& in) {
  hal::CanFrame f;
  f.id = in.u32();
  const std::uint8_t flags = in.u8();
  f.extended_id = (flags & 1) != 0;
  f.fd = (flags & 2) != 0;
  f.bit_rate_switch = (flags & 4) != 0;
  f.length = in.u8();
  in.copy(f.data.data(), f.data.size());
  if (!hal::is_valid(f)) return;                                        // the precondition of to_can_frame / to_canfd_frame
  std::fill(f.data.begin() + f.length, f.data.end(), std::uint8_t{0});  // bytes past the length are not the frame's
  f.receive_time = kStamp;
  hal::CanFrame back;
  back.receive_time = kStamp;
  if (!f.fd) {
    const can_frame k = to_can_frame(f);
    ERM_FUZZ_CHECK(std::all_of(k.data + k.len, k.data + CAN_MAX_DLEN, [](__u8 b) { return b == 0; }));
    ERM_FUZZ_CHECK(from_can_frame(k, back));
  } else {
    const canfd_frame k = to_canfd_frame(f);
    ERM_FUZZ_CHECK(std::all_of(k.data + k.len, k.data + CANFD_MAX_DLEN, [](__u8 b) { return b == 0; }));
    ERM_FUZZ_CHECK(from_canfd_frame(k, back));
  }
  ERM_FUZZ_CHECK(same(back, f));
}

void receive_time(Bytes& in) {
  if (in.size() < 24) return;
  constexpr std::uint64_t kRange = 1ULL << 62;
  const auto kernel_ns = static_cast<std::int64_t>(in.u64() % kRange);
  ClockPair now;
  now.realtime_ns = static_cast<std::int64_t>(in.u64() % kRange);
  now.monotonic_ns = static_cast<std::int64_t>(in.u64() % kRange);
  const std::int64_t t = monotonic_receive_time(kernel_ns, now).time_since_epoch().count();
  ERM_FUZZ_CHECK(t >= 0 && t <= now.monotonic_ns);
  const std::int64_t shifted = kernel_ns + (now.monotonic_ns - now.realtime_ns);
  if (shifted >= 0 && shifted <= now.monotonic_ns) ERM_FUZZ_CHECK(t == shifted);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(kernel_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(kernel_ns % 1'000'000'000);
  ERM_FUZZ_CHECK(to_nanoseconds(ts) == kernel_ns);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const std::uint8_t mode = in.u8();
  if ((mode & 1) == 0) {
    kernel_to_hal((mode & 2) != 0, in);
  } else {
    hal_to_kernel(in);
  }
  receive_time(in);
  return 0;
}
