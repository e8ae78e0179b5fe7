// The in-process loopback CAN bus: direction, order, receive times, queue limits, frame
// validity and bus-off, each as the firmware would observe it through hal::CanPort.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/types/can_frame.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::Status;
using erm::drivers::LoopbackCanBus;
using erm::drivers::SimulatedClock;
using erm::hal::CanBusState;
using erm::hal::CanFrame;
using erm::hal::TimePoint;
using namespace std::chrono_literals;

namespace {

constexpr std::size_t kCapacity = LoopbackCanBus::kQueueCapacity;

// A classic frame whose every field follows from `n`, so a received frame says which it was.
CanFrame numbered_frame(std::uint32_t n) {
  CanFrame f;
  f.id = 0x100 + (n % 0x600);
  f.length = static_cast<std::uint8_t>(n % 9);
  for (std::size_t i = 0; i < f.length; ++i) f.data[i] = static_cast<std::uint8_t>(n * 7 + i);
  return f;
}

bool is_numbered_frame(const CanFrame& f, std::uint32_t n) {
  const CanFrame expected = numbered_frame(n);
  return f.id == expected.id && !f.extended_id && !f.fd && f.length == expected.length &&
         f.data == expected.data;
}

using erm::test::opaque;

}  // namespace

TEST_CASE("a frame sent on one node arrives on the other only", "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  erm::hal::CanPort& a = bus.node_a();
  erm::hal::CanPort& b = bus.node_b();
  CanFrame out;

  REQUIRE(a.try_receive(out) == Status::empty);
  REQUIRE(b.try_receive(out) == Status::empty);

  REQUIRE(a.try_send(numbered_frame(1)) == Status::ok);
  REQUIRE(a.try_receive(out) == Status::empty);  // not echoed to the sender
  REQUIRE(b.try_receive(out) == Status::ok);
  REQUIRE(is_numbered_frame(out, 1));
  REQUIRE(b.try_receive(out) == Status::empty);  // delivered exactly once

  REQUIRE(b.try_send(numbered_frame(2)) == Status::ok);
  REQUIRE(b.try_receive(out) == Status::empty);
  REQUIRE(a.try_receive(out) == Status::ok);
  REQUIRE(is_numbered_frame(out, 2));
  REQUIRE(a.try_receive(out) == Status::empty);
}

TEST_CASE("the two directions are independent queues", "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  for (std::uint32_t n = 0; n < kCapacity; ++n) REQUIRE(bus.node_a().try_send(numbered_frame(n)) == Status::ok);
  // a -> b is full; b -> a is still empty and takes frames.
  REQUIRE(bus.node_b().try_send(numbered_frame(1000)) == Status::ok);
  CanFrame out;
  REQUIRE(bus.node_a().try_receive(out) == Status::ok);
  REQUIRE(is_numbered_frame(out, 1000));
  REQUIRE(bus.node_b().error_state().tx_errors == 0);
  REQUIRE(bus.node_a().error_state().rx_overruns == 0);
}

TEST_CASE("frames arrive in order and intact across the queue's wrap-around", "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  std::uint32_t sent = 0, received = 0;
  CanFrame out;

  // Move the ring's head to the middle, then fill it completely: the stored frames wrap.
  for (; sent < 40; ++sent) REQUIRE(bus.node_a().try_send(numbered_frame(sent)) == Status::ok);
  for (; received < 40; ++received) {
    REQUIRE(bus.node_b().try_receive(out) == Status::ok);
    REQUIRE(is_numbered_frame(out, received));
  }
  for (std::size_t k = 0; k < kCapacity; ++k, ++sent) {
    REQUIRE(bus.node_a().try_send(numbered_frame(sent)) == Status::ok);
  }
  for (; received < sent; ++received) {
    REQUIRE(bus.node_b().try_receive(out) == Status::ok);
    REQUIRE(is_numbered_frame(out, received));
  }
  REQUIRE(bus.node_b().try_receive(out) == Status::empty);

  // Interleaved: three in, two out, many times round the ring, never more than the capacity.
  while (sent < 2000) {
    for (int k = 0; k < 3; ++k, ++sent) REQUIRE(bus.node_a().try_send(numbered_frame(sent)) == Status::ok);
    for (int k = 0; k < 2; ++k, ++received) {
      REQUIRE(bus.node_b().try_receive(out) == Status::ok);
      REQUIRE(is_numbered_frame(out, received));
    }
    if (sent - received >= kCapacity - 3) {
      while (bus.node_b().try_receive(out) == Status::ok) {
        REQUIRE(is_numbered_frame(out, received));
        ++received;
      }
    }
  }
  while (bus.node_b().try_receive(out) == Status::ok) {
    REQUIRE(is_numbered_frame(out, received));
    ++received;
  }
  REQUIRE(received == sent);
  REQUIRE(bus.node_a().error_state().tx_errors == 0);
  REQUIRE(bus.node_b().error_state().rx_overruns == 0);
}

TEST_CASE("an FD frame with 64 bytes and an extended id crosses unchanged", "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  CanFrame f;
  f.id = erm::hal::kMaxExtendedId;
  f.extended_id = true;
  f.fd = true;
  f.bit_rate_switch = true;
  f.length = erm::hal::kMaxFdLength;
  for (std::size_t i = 0; i < f.data.size(); ++i) f.data[i] = static_cast<std::uint8_t>(255 - i);
  REQUIRE(bus.node_b().try_send(f) == Status::ok);
  CanFrame out;
  REQUIRE(bus.node_a().try_receive(out) == Status::ok);
  REQUIRE(out.id == f.id);
  REQUIRE(out.extended_id);
  REQUIRE(out.fd);
  REQUIRE(out.bit_rate_switch);
  REQUIRE(out.length == 64);
  REQUIRE(out.data == f.data);
}

TEST_CASE("receive_time is the clock at the send, not at the receive", "[drivers][can]") {
  SimulatedClock clock(TimePoint{5s});
  LoopbackCanBus bus(clock);
  CanFrame stale = numbered_frame(0);
  stale.receive_time = TimePoint{123ms};  // whatever the sender left there is overwritten
  REQUIRE(bus.node_a().try_send(stale) == Status::ok);
  clock.advance(10ms);
  REQUIRE(bus.node_a().try_send(numbered_frame(1)) == Status::ok);
  clock.advance(7ms);
  REQUIRE(bus.node_a().try_send(numbered_frame(2)) == Status::ok);
  clock.advance(1s);  // receiving later does not change the stamps

  CanFrame out;
  REQUIRE(bus.node_b().try_receive(out) == Status::ok);
  REQUIRE(out.receive_time == TimePoint{5s});
  REQUIRE(bus.node_b().try_receive(out) == Status::ok);
  REQUIRE(out.receive_time == TimePoint{5s + 10ms});
  REQUIRE(bus.node_b().try_receive(out) == Status::ok);
  REQUIRE(out.receive_time == TimePoint{5s + 17ms});
}

TEST_CASE("exactly kQueueCapacity frames fit; the next is refused and counted on both sides",
          "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  STATIC_REQUIRE(kCapacity == 64);
  for (std::uint32_t n = 0; n < kCapacity; ++n) REQUIRE(bus.node_a().try_send(numbered_frame(n)) == Status::ok);
  REQUIRE(bus.node_a().error_state().tx_errors == 0);

  REQUIRE(bus.node_a().try_send(numbered_frame(999)) == Status::capacity_exceeded);
  REQUIRE(bus.node_a().try_send(numbered_frame(998)) == Status::capacity_exceeded);
  const auto sender = bus.node_a().error_state();
  const auto receiver = bus.node_b().error_state();
  REQUIRE(sender.tx_errors == 2);
  REQUIRE(sender.rx_overruns == 0);
  REQUIRE(receiver.rx_overruns == 2);
  REQUIRE(receiver.tx_errors == 0);
  REQUIRE(sender.bus_state == CanBusState::error_active);  // a full queue is not a bus fault

  // The refused frames were dropped: the queue holds the first 64, in order, and no more.
  CanFrame out;
  for (std::uint32_t n = 0; n < kCapacity; ++n) {
    REQUIRE(bus.node_b().try_receive(out) == Status::ok);
    REQUIRE(is_numbered_frame(out, n));
  }
  REQUIRE(bus.node_b().try_receive(out) == Status::empty);

  // Room again: sending works, the counters keep their history.
  REQUIRE(bus.node_a().try_send(numbered_frame(7)) == Status::ok);
  REQUIRE(bus.node_a().error_state().tx_errors == 2);
  REQUIRE(bus.node_b().error_state().rx_overruns == 2);
}

TEST_CASE("invalid frames are refused, counted and never delivered", "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);

  CanFrame bad_standard_id = numbered_frame(0);
  bad_standard_id.id = erm::hal::kMaxStandardId + 1;  // needs extended_id
  CanFrame bad_extended_id = numbered_frame(0);
  bad_extended_id.extended_id = true;
  bad_extended_id.id = erm::hal::kMaxExtendedId + 1;
  CanFrame classic_nine = numbered_frame(0);
  classic_nine.length = 9;
  CanFrame fd_length_nine = numbered_frame(0);
  fd_length_nine.fd = true;
  fd_length_nine.length = 9;  // FD lengths above 8 are 12, 16, 20, 24, 32, 48, 64
  CanFrame fd_too_long = numbered_frame(0);
  fd_too_long.fd = true;
  fd_too_long.length = 65;
  CanFrame classic_with_brs = numbered_frame(0);
  classic_with_brs.bit_rate_switch = true;

  std::uint32_t refused = 0;
  for (const CanFrame& f : {bad_standard_id, bad_extended_id, classic_nine, fd_length_nine, fd_too_long,
                            classic_with_brs}) {
    REQUIRE_FALSE(erm::hal::is_valid(f));
    REQUIRE(bus.node_a().try_send(f) == Status::invalid_argument);
    REQUIRE(bus.node_a().error_state().tx_errors == ++refused);
  }
  CanFrame out;
  REQUIRE(bus.node_b().try_receive(out) == Status::empty);
  REQUIRE(bus.node_b().error_state().rx_overruns == 0);  // refused at the sender, not lost at the receiver
  REQUIRE(bus.node_b().error_state().tx_errors == 0);

  // The boundaries themselves are valid and pass.
  CanFrame classic_eight = numbered_frame(0);
  classic_eight.length = 8;
  CanFrame fd_twelve = numbered_frame(0);
  fd_twelve.fd = true;
  fd_twelve.length = 12;
  CanFrame max_standard = numbered_frame(0);
  max_standard.id = erm::hal::kMaxStandardId;
  for (const CanFrame& f : {classic_eight, fd_twelve, max_standard}) REQUIRE(bus.node_a().try_send(f) == Status::ok);
  REQUIRE(bus.node_a().error_state().tx_errors == refused);
}

TEST_CASE("bus off: both nodes report it, send and receive fail, recovery restores the bus",
          "[drivers][can]") {
  SimulatedClock clock;
  LoopbackCanBus bus(clock);
  REQUIRE(bus.node_a().try_send(numbered_frame(1)) == Status::ok);  // queued before the fault

  bus.set_bus_off(true);
  REQUIRE(bus.node_a().error_state().bus_state == CanBusState::bus_off);
  REQUIRE(bus.node_b().error_state().bus_state == CanBusState::bus_off);
  CanFrame out = numbered_frame(77);
  REQUIRE(bus.node_a().try_send(numbered_frame(2)) == Status::io_error);
  REQUIRE(bus.node_b().try_send(numbered_frame(3)) == Status::io_error);
  REQUIRE(bus.node_b().try_receive(out) == Status::io_error);
  REQUIRE(bus.node_a().try_receive(out) == Status::io_error);
  REQUIRE(is_numbered_frame(out, 77));                 // untouched by a failed receive
  REQUIRE(bus.node_a().error_state().tx_errors == 1);  // a frame it failed to send
  REQUIRE(bus.node_b().error_state().tx_errors == 1);
  REQUIRE(bus.node_b().error_state().rx_overruns == 0);
  // An invalid frame is still called invalid: the frame is checked before the bus.
  CanFrame classic_nine = numbered_frame(0);
  classic_nine.length = 9;
  REQUIRE(bus.node_a().try_send(classic_nine) == Status::invalid_argument);

  clock.advance(100ms);
  bus.set_bus_off(false);
  REQUIRE(bus.node_a().error_state().bus_state == CanBusState::error_active);
  REQUIRE(bus.node_b().error_state().bus_state == CanBusState::error_active);
  // The frame queued before the fault is still there, with its original time; the ones sent
  // during the fault were not queued.
  REQUIRE(bus.node_b().try_receive(out) == Status::ok);
  REQUIRE(is_numbered_frame(out, 1));
  REQUIRE(out.receive_time == TimePoint{});
  REQUIRE(bus.node_b().try_receive(out) == Status::empty);
  REQUIRE(bus.node_a().try_receive(out) == Status::empty);
  REQUIRE(bus.node_a().try_send(numbered_frame(4)) == Status::ok);
  REQUIRE(bus.node_b().try_receive(out) == Status::ok);
  REQUIRE(is_numbered_frame(out, 4));
  REQUIRE(out.receive_time == TimePoint{100ms});
}

TEST_CASE("sending and receiving allocate nothing", "[drivers][can][alloc]") {
  SimulatedClock clock;
  auto bus = std::make_unique<LoopbackCanBus>(clock);  // built before the scopes
  erm::hal::CanPort& a = bus->node_a();
  erm::hal::CanPort& b = bus->node_b();
  CanFrame out;

  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    (void)a.try_send(numbered_frame(0));
    delete static_cast<int*>(opaque(new int(1)));
    (void)b.try_receive(out);
    REQUIRE(control.allocations() >= 1);
  }

  // No REQUIRE inside the loop: the test framework's own bookkeeping is not under test.
  std::uint32_t mismatches = 0, statuses_not_ok = 0;
  erm::test::AllocationScope scope;
  for (std::uint32_t n = 0; n < 20'000; ++n) {
    clock.advance(1ms);
    if (a.try_send(numbered_frame(n)) != Status::ok) ++statuses_not_ok;
    if (b.try_send(numbered_frame(n + 1)) != Status::ok) ++statuses_not_ok;
    if (b.try_receive(out) != Status::ok || !is_numbered_frame(out, n)) ++mismatches;
    if (a.try_receive(out) != Status::ok || !is_numbered_frame(out, n + 1)) ++mismatches;
    (void)a.error_state();
  }
  // Also the refusing paths: a full queue, an invalid frame, bus off.
  for (std::size_t k = 0; k <= kCapacity; ++k) (void)a.try_send(numbered_frame(1));
  CanFrame classic_nine = numbered_frame(0);
  classic_nine.length = 9;
  (void)a.try_send(classic_nine);
  bus->set_bus_off(true);
  (void)a.try_send(numbered_frame(1));
  (void)b.try_receive(out);
  bus->set_bus_off(false);
  const std::uint64_t allocations = scope.allocations();

  REQUIRE(allocations == 0);
  REQUIRE(statuses_not_ok == 0);
  REQUIRE(mismatches == 0);
  REQUIRE(a.error_state().tx_errors == 3);  // one overrun, one invalid, one bus off
  REQUIRE(b.error_state().rx_overruns == 1);
}
