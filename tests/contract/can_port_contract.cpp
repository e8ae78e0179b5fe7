#include "tests/contract/can_port_contract.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "hal/base/status.hpp"
#include "hal/types/can_frame.hpp"
#include "tests/support/alloc_counter.hpp"

namespace erm::contract {
namespace {

using base::Status;
using hal::CanFrame;
using namespace std::chrono_literals;

// A classic frame whose every field follows from `n`; bytes 0 and 1 carry n, so the receiver
// can tell which frame it got and in what order.
CanFrame numbered_frame(std::uint32_t n) noexcept {
  CanFrame f;
  f.id = 0x100 + (n % 0x600);
  f.length = static_cast<std::uint8_t>(2 + n % 7);
  f.data[0] = static_cast<std::uint8_t>(n & 0xFF);
  f.data[1] = static_cast<std::uint8_t>((n >> 8) & 0xFF);
  for (std::size_t i = 2; i < f.length; ++i) f.data[i] = static_cast<std::uint8_t>(n * 7 + i);
  return f;
}

std::uint32_t number_of(const CanFrame& f) noexcept {
  return static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8;
}

// What the receiver must see of a sent frame: everything but the receive time.
bool same_frame(const CanFrame& sent, const CanFrame& got) noexcept {
  if (sent.id != got.id || sent.extended_id != got.extended_id || sent.fd != got.fd ||
      sent.bit_rate_switch != got.bit_rate_switch || sent.length != got.length)
    return false;
  for (std::size_t i = 0; i < sent.length; ++i)
    if (sent.data[i] != got.data[i]) return false;
  return true;
}

std::string frame_text(const CanFrame& f) {
  return "id " + std::to_string(f.id) + (f.extended_id ? " extended" : "") + (f.fd ? " FD" : "") +
         (f.bit_rate_switch ? " BRS" : "") + ", " + std::to_string(f.length) + " bytes";
}

std::string status_text(Status s) { return base::to_string(s); }

std::string frames_arrive_whole(CanPortFixture& fx) {
  std::array<CanFrame, 5> frames{};
  frames[0] = numbered_frame(6);  // 8 bytes
  frames[0].id = 0x123;
  frames[1].id = hal::kMaxExtendedId;  // no data
  frames[1].extended_id = true;
  frames[2] = numbered_frame(1);  // 3 bytes, the largest standard id
  frames[2].id = hal::kMaxStandardId;
  frames[3].fd = frames[4].fd = true;  // FD frames only where the bus carries them
  frames[3].bit_rate_switch = true;
  frames[3].length = hal::kMaxFdLength;
  frames[4].length = 12;
  for (std::size_t i = 0; i < hal::kMaxFdLength; ++i) frames[3].data[i] = frames[4].data[i] = static_cast<std::uint8_t>(255 - i);
  const std::size_t count = fx.carries_fd() ? frames.size() : 3;
  for (std::size_t k = 0; k < count; ++k) {
    CanFrame sent = frames[k];
    const hal::TimePoint before = fx.now();
    sent.receive_time = before - 1h;  // whatever the sender leaves there is not the receive time
    if (const Status s = fx.sender().try_send(sent); s != Status::ok) return frame_text(sent) + ": send gave " + status_text(s);
    fx.let_frames_arrive();
    const hal::TimePoint after = fx.now();
    CanFrame got;
    if (const Status s = fx.receiver().try_receive(got); s != Status::ok)
      return frame_text(sent) + ": receive gave " + status_text(s);
    if (!same_frame(sent, got)) return frame_text(sent) + " arrived as " + frame_text(got) + " or with other data";
    if (got.receive_time < before || got.receive_time > after)
      return frame_text(sent) + ": receive time outside the send and the receive";
  }
  return "";
}

std::string empty_port_says_empty_at_once(CanPortFixture& fx) {
  CanFrame out;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < 20; ++k) {
    if (const Status s = fx.receiver().try_receive(out); s != Status::empty) return "empty receiver gave " + status_text(s);
    if (const Status s = fx.sender().try_receive(out); s != Status::empty) return "empty sender gave " + status_text(s);
  }
  // Forty non-blocking calls take microseconds; a port that waits for a frame takes far longer.
  if (std::chrono::steady_clock::now() - start > 50ms) return "40 receives on empty ports took over 50 ms: they block";
  if (fx.sender().try_send(numbered_frame(1)) != Status::ok) return "a send failed";
  fx.let_frames_arrive();
  if (fx.receiver().try_receive(out) != Status::ok) return "the frame did not arrive";
  if (const Status s = fx.receiver().try_receive(out); s != Status::empty) return "drained receiver gave " + status_text(s);
  return "";
}

std::string bad_frames_refused(CanPortFixture& fx) {
  std::array<CanFrame, 9> bad{};
  bad[0].length = 9;                  // classic: at most 8 bytes
  bad[1].length = hal::kMaxFdLength;  // longer than classic without the FD format
  bad[2].fd = true;
  bad[2].length = 9;  // FD lengths above 8 are 12, 16, 20, 24, 32, 48, 64
  bad[3].fd = true;
  bad[3].length = hal::kMaxFdLength + 1;
  bad[4].id = hal::kMaxStandardId + 1;  // needs the extended format
  bad[5].extended_id = true;
  bad[5].id = hal::kMaxExtendedId + 1;
  bad[6].bit_rate_switch = true;  // a bit rate switch on a classic frame
  bad[7].fd = true;               // on a classic bus, FD frames of any length
  bad[7].length = 12;
  bad[8].fd = true;
  bad[8].length = 8;
  const std::size_t count = fx.carries_fd() ? 7 : bad.size();
  for (std::size_t k = 0; k < count; ++k)
    if (const Status s = fx.sender().try_send(bad[k]); s != Status::invalid_argument)
      return frame_text(bad[k]) + ": gave " + status_text(s) + ", not invalid_argument";
  fx.let_frames_arrive();
  CanFrame out;
  if (fx.receiver().try_receive(out) != Status::empty) return "a refused frame arrived: " + frame_text(out);
  return "";
}

std::string full_queue_refuses(CanPortFixture& fx) {
  const std::size_t bound = fx.queue_bound();
  const std::uint32_t tx_errors_before = fx.sender().error_state().tx_errors;
  std::size_t accepted = 0, refused = 0;
  for (std::uint32_t n = 0; n < bound + 8; ++n) {
    const Status s = fx.sender().try_send(numbered_frame(n));
    if (s == Status::ok) ++accepted;
    else if (s == Status::capacity_exceeded) ++refused;
    else return "send " + std::to_string(n) + " into a filling queue gave " + status_text(s);
    fx.let_frames_arrive();
  }
  if (refused == 0) return std::to_string(bound + 8) + " frames unreceived, none refused: the queue is not bounded";
  if (fx.sender().error_state().tx_errors - tx_errors_before != refused)
    return std::to_string(refused) + " refused frames, tx_errors counted " +
           std::to_string(fx.sender().error_state().tx_errors - tx_errors_before);
  CanFrame out;
  std::size_t received = 0;
  std::uint32_t last = 0;
  while (fx.receiver().try_receive(out) == Status::ok && received <= bound + 8) {
    if (received > 0 && number_of(out) <= last) return "frames arrived out of order";
    last = number_of(out);
    ++received;
  }
  if (received > bound) return std::to_string(received) + " frames waited, more than the bound " + std::to_string(bound);
  if (received != accepted) return std::to_string(accepted) + " frames accepted, " + std::to_string(received) + " arrived";
  if (fx.sender().try_send(numbered_frame(7)) != Status::ok) return "no send after the queue was drained";
  fx.let_frames_arrive();
  if (fx.receiver().try_receive(out) != Status::ok || number_of(out) != 7) return "no frame after the queue was drained";
  return "";
}

std::string own_frames_not_read_back(CanPortFixture& fx) {
  CanFrame out;
  for (std::uint32_t n = 0; n < 3; ++n)
    if (fx.sender().try_send(numbered_frame(n)) != Status::ok) return "a send failed";
  fx.let_frames_arrive();
  if (fx.sender().try_receive(out) != Status::empty) return "the sender read back its own frame " + frame_text(out);
  for (std::uint32_t n = 0; n < 3; ++n)
    if (fx.receiver().try_receive(out) != Status::ok || number_of(out) != n) return "frame " + std::to_string(n) + " missing";
  if (fx.receiver().try_send(numbered_frame(9)) != Status::ok) return "the receiver's send failed";
  fx.let_frames_arrive();
  if (fx.receiver().try_receive(out) != Status::empty) return "the receiver read back its own frame";
  if (fx.sender().try_receive(out) != Status::ok || number_of(out) != 9) return "the receiver's frame did not reach the sender";
  return "";
}

std::string error_state_reports(CanPortFixture& fx) {
  for (hal::CanPort* port : {&fx.sender(), &fx.receiver()}) {
    const hal::CanErrorState e = port->error_state();
    if (e.bus_state != hal::CanBusState::error_active || e.tx_errors != 0 || e.rx_overruns != 0)
      return "a fresh port is not error-active with zero counts";
  }
  CanFrame nine;
  nine.length = 9;
  (void)fx.sender().try_send(nine);
  for (std::uint32_t n = 0; n < 4; ++n) (void)fx.sender().try_send(numbered_frame(n));
  fx.let_frames_arrive();
  CanFrame out;
  while (fx.receiver().try_receive(out) == Status::ok) {
  }
  const hal::CanErrorState sender = fx.sender().error_state();
  if (sender.tx_errors != 1) return "one refused frame, tx_errors " + std::to_string(sender.tx_errors);
  if (sender.bus_state != hal::CanBusState::error_active) return "a refused frame is not a bus fault, yet the state changed";
  const hal::CanErrorState receiver = fx.receiver().error_state();
  if (receiver.tx_errors != 0 || receiver.rx_overruns != 0 || receiver.bus_state != hal::CanBusState::error_active)
    return "the receiver counted an error of the sender's";
  return "";
}

using erm::test::opaque;

std::string traffic_allocates_nothing(CanPortFixture& fx) {
  CanFrame out;
  (void)fx.sender().try_send(numbered_frame(0));  // first use: a driver may set up here
  fx.let_frames_arrive();
  (void)fx.receiver().try_receive(out);
  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    (void)fx.sender().try_send(numbered_frame(1));
    delete static_cast<int*>(opaque(new int(1)));
    fx.let_frames_arrive();
    (void)fx.receiver().try_receive(out);
    if (control.allocations() == 0) return "the allocation counter saw nothing (positive control)";
  }
  std::uint32_t failures = 0;
  erm::test::AllocationScope scope;
  for (std::uint32_t n = 0; n < 2000; ++n) {
    if (fx.sender().try_send(numbered_frame(n)) != Status::ok) ++failures;
    if (fx.receiver().try_send(numbered_frame(n + 1)) != Status::ok) ++failures;
    fx.let_frames_arrive();
    if (fx.receiver().try_receive(out) != Status::ok || number_of(out) != n) ++failures;
    if (fx.sender().try_receive(out) != Status::ok || number_of(out) != n + 1) ++failures;
    (void)fx.sender().error_state();
  }
  // The refusing paths too: an invalid frame, a full queue.
  CanFrame nine;
  nine.length = 9;
  (void)fx.sender().try_send(nine);
  for (std::size_t k = 0; k <= fx.queue_bound(); ++k) (void)fx.sender().try_send(numbered_frame(1));
  fx.let_frames_arrive();
  while (fx.receiver().try_receive(out) == Status::ok) {
  }
  const std::uint64_t allocations = scope.allocations();
  if (failures != 0) return std::to_string(failures) + " sends or receives failed in plain traffic";
  if (allocations != 0) return "sends and receives allocated " + std::to_string(allocations) + " times";
  return "";
}

constexpr std::array kClauses = {
    CanPortClause{"a frame arrives whole, stamped between send and receive", frames_arrive_whole},
    CanPortClause{"an empty port says empty at once", empty_port_says_empty_at_once},
    CanPortClause{"frames the bus cannot carry are refused", bad_frames_refused},
    CanPortClause{"a full queue refuses with capacity_exceeded, counted", full_queue_refuses},
    CanPortClause{"own frames are not read back", own_frames_not_read_back},
    CanPortClause{"the error state reports", error_state_reports},
    CanPortClause{"traffic allocates nothing", traffic_allocates_nothing},
};

}  // namespace

std::span<const CanPortClause> can_port_clauses() { return kClauses; }

}  // namespace erm::contract
