// Every hal::CanPort driver keeps the port's contract (tests/contract/can_port_contract.hpp):
// the loopback bus now, in both directions; ports broken on purpose show that each clause
// catches what it names. The SocketCAN driver will add its fixture (two sockets on vcan) here.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "drivers/can_loopback/loopback_can_bus.hpp"
#include "drivers/clock/simulated_clock.hpp"
#include "tests/contract/can_port_contract.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::Status;
using erm::contract::CanPortFixture;
using erm::hal::CanFrame;
using erm::hal::CanPort;
using namespace std::chrono_literals;

namespace {

// The loopback bus: node a sends and node b receives, or the other way round. The clock stands
// at 5 s, so a receive time left at zero is wrong, and moves 1 ms whenever frames may arrive.
class LoopbackFixture : public CanPortFixture {
 public:
  explicit LoopbackFixture(bool b_sends = false) : b_sends_(b_sends) {}
  CanPort& sender() override { return b_sends_ ? bus_.node_b() : bus_.node_a(); }
  CanPort& receiver() override { return b_sends_ ? bus_.node_a() : bus_.node_b(); }
  erm::hal::TimePoint now() const override { return clock_.now(); }
  void let_frames_arrive() override { clock_.advance(1ms); }
  bool carries_fd() const override { return true; }
  std::size_t queue_bound() const override { return erm::drivers::LoopbackCanBus::kQueueCapacity; }

 private:
  bool b_sends_;
  erm::drivers::SimulatedClock clock_{erm::hal::TimePoint{5s}};
  erm::drivers::LoopbackCanBus bus_{clock_};
};

// A port in front of another, with one defect (or, as classic_only, the restriction of a
// classic CAN driver).
enum class Defect {
  none,
  classic_only,
  corrupts,
  unstamped,
  blocks_when_empty,
  ok_when_empty,
  swallows_invalid,
  hides_overflow,
  uncounted,
  echoes_own,
  reports_bus_off,
  allocates,
};

using erm::test::opaque;

class AlteredPort final : public CanPort {
 public:
  AlteredPort(CanPort& inner, Defect defect) : inner_(inner), defect_(defect) {}

  Status try_send(const CanFrame& frame) noexcept override {
    if (defect_ == Defect::allocates) delete static_cast<int*>(opaque(new int(1)));
    if (defect_ == Defect::classic_only && frame.fd) {
      ++refused_;
      return Status::invalid_argument;
    }
    if (defect_ == Defect::swallows_invalid && !erm::hal::is_valid(frame)) return Status::ok;
    const Status s = inner_.try_send(frame);
    if (defect_ == Defect::hides_overflow && s == Status::capacity_exceeded) return Status::ok;
    if (defect_ == Defect::echoes_own && s == Status::ok) {
      echo_ = frame;
      has_echo_ = true;
    }
    return s;
  }

  Status try_receive(CanFrame& out) noexcept override {
    if (has_echo_) {
      out = echo_;
      has_echo_ = false;
      return Status::ok;
    }
    const Status s = inner_.try_receive(out);
    if (s == Status::empty && defect_ == Defect::blocks_when_empty) std::this_thread::sleep_for(5ms);
    if (s == Status::empty && defect_ == Defect::ok_when_empty) return Status::ok;
    if (s == Status::ok && defect_ == Defect::corrupts) out.data[out.length > 0 ? out.length - 1 : 0] ^= 1;
    if (s == Status::ok && defect_ == Defect::corrupts && out.length == 0) out.extended_id = !out.extended_id;
    if (s == Status::ok && defect_ == Defect::unstamped) out.receive_time = {};
    return s;
  }

  erm::hal::CanErrorState error_state() const noexcept override {
    erm::hal::CanErrorState e = inner_.error_state();
    e.tx_errors += refused_;
    if (defect_ == Defect::uncounted) e.tx_errors = 0;
    if (defect_ == Defect::reports_bus_off) e.bus_state = erm::hal::CanBusState::bus_off;
    return e;
  }

 private:
  CanPort& inner_;
  Defect defect_;
  std::uint32_t refused_ = 0;
  CanFrame echo_{};
  bool has_echo_ = false;
};

class AlteredFixture final : public CanPortFixture {
 public:
  explicit AlteredFixture(Defect defect) : sender_(bus_.sender(), defect), receiver_(bus_.receiver(), defect), classic_(defect == Defect::classic_only) {}
  CanPort& sender() override { return sender_; }
  CanPort& receiver() override { return receiver_; }
  erm::hal::TimePoint now() const override { return bus_.now(); }
  void let_frames_arrive() override { bus_.let_frames_arrive(); }
  bool carries_fd() const override { return !classic_; }
  std::size_t queue_bound() const override { return bus_.queue_bound(); }

 private:
  LoopbackFixture bus_;
  AlteredPort sender_;
  AlteredPort receiver_;
  bool classic_;
};

// The loopback bus (an FD bus) declared classic-only: it accepts FD frames it should refuse.
class ClaimsClassicFixture final : public CanPortFixture {
 public:
  CanPort& sender() override { return bus_.sender(); }
  CanPort& receiver() override { return bus_.receiver(); }
  erm::hal::TimePoint now() const override { return bus_.now(); }
  void let_frames_arrive() override { bus_.let_frames_arrive(); }
  bool carries_fd() const override { return false; }
  std::size_t queue_bound() const override { return bus_.queue_bound(); }

 private:
  LoopbackFixture bus_;
};

void check_every_clause(const erm::contract::MakeCanPortFixture& make) {
  for (const auto& clause : erm::contract::can_port_clauses()) {
    INFO(clause.name);
    const auto fixture = make();  // a fresh bus for each clause
    CHECK(clause.check(*fixture) == "");
  }
}

// The clause of that name on a fresh fixture ("" if kept).
std::string verdict(CanPortFixture&& fixture, const std::string& clause) {
  for (const auto& c : erm::contract::can_port_clauses())
    if (clause == c.name) return c.check(fixture);
  FAIL("no clause named " << clause);
  return "";
}

}  // namespace

TEST_CASE("the loopback bus keeps the CanPort contract, node a to node b", "[contract][can]") {
  check_every_clause([] { return std::make_unique<LoopbackFixture>(false); });
}

TEST_CASE("the loopback bus keeps the CanPort contract, node b to node a", "[contract][can]") {
  check_every_clause([] { return std::make_unique<LoopbackFixture>(true); });
}

TEST_CASE("a classic-only port can keep the CanPort contract (its refusal of FD frames)", "[contract][can]") {
  check_every_clause([] { return std::make_unique<AlteredFixture>(Defect::classic_only); });
  check_every_clause([] { return std::make_unique<AlteredFixture>(Defect::none); });  // the decorator itself is faithful
}

TEST_CASE("each clause of the CanPort contract catches the breach it names", "[contract][can]") {
  const auto broken = [](Defect d, const char* clause) { return verdict(AlteredFixture(d), clause); };
  CHECK(broken(Defect::corrupts, "a frame arrives whole, stamped between send and receive") != "");
  CHECK(broken(Defect::unstamped, "a frame arrives whole, stamped between send and receive") != "");
  CHECK(broken(Defect::blocks_when_empty, "an empty port says empty at once") != "");
  CHECK(broken(Defect::ok_when_empty, "an empty port says empty at once") != "");
  CHECK(broken(Defect::swallows_invalid, "frames the bus cannot carry are refused") != "");
  CHECK(verdict(ClaimsClassicFixture(), "frames the bus cannot carry are refused") != "");
  CHECK(broken(Defect::hides_overflow, "a full queue refuses with capacity_exceeded, counted") != "");
  CHECK(broken(Defect::uncounted, "a full queue refuses with capacity_exceeded, counted") != "");
  CHECK(broken(Defect::echoes_own, "own frames are not read back") != "");
  CHECK(broken(Defect::uncounted, "the error state reports") != "");
  CHECK(broken(Defect::reports_bus_off, "the error state reports") != "");
  CHECK(broken(Defect::allocates, "traffic allocates nothing") != "");
}
