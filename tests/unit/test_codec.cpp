#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "hal/base/split_mix.hpp"
#include "runtime/codec/alive_counter.hpp"
#include "runtime/codec/crc8.hpp"
#include "runtime/codec/messages.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace erm;
using namespace erm::codec;

namespace {

using Bytes = std::vector<std::uint8_t>;

constexpr double kHalfStep = 0.5 / 65535.0;  // the u16 quantisation bound
constexpr double kSlack = 1e-12;             // floating-point noise on top of it

// CRC-8 SAE J1850 straight from its definition, bit by bit: the reference for the codec's table.
std::uint8_t reference_crc8(const Bytes& bytes) {
  unsigned crc = 0xFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc & 0x80U) != 0 ? ((crc << 1) ^ 0x1DU) & 0xFFU : (crc << 1) & 0xFFU;
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

Bytes bytes_of(std::string_view text) { return Bytes(text.begin(), text.end()); }

// What byte 7 must be: the reference CRC over ID low, ID high, bytes 0..6.
std::uint8_t reference_message_crc(const hal::CanFrame& frame) {
  Bytes input{static_cast<std::uint8_t>(frame.id & 0xFFU), static_cast<std::uint8_t>(frame.id >> 8)};
  input.insert(input.end(), frame.data.begin(), frame.data.begin() + 7);
  return reference_crc8(input);
}

// Gives an edited frame a valid CRC again, so that a test reaches the checks behind the CRC.
void reseal(hal::CanFrame& frame) { frame.data[7] = reference_message_crc(frame); }

double sanitised_a1(double a1) { return hal::sanitize({a1, 0.5}).a1; }
double sanitised_a2(double a2) { return hal::sanitize({0.5, a2}).a2; }

hal::CanFrame sample_frame(std::uint32_t id) {
  switch (id) {
    case kPolicyCommandId: return encode(PolicyCommand{{0.3, 0.8}}, 9);
    case kTestTriggerId: return encode(TestTrigger{true}, 9);
    case kVehicleStatusId: return encode(hal::VehicleStatus{5.55, -0.12, 0.034}, 9);
    case kErmStatusId: return encode(ErmStatus{kSupervisorResponding, 12, 41.25, -3.5, true, kFaultPolicyStale, 5}, 9);
    default: return encode(ActuatorCommand{{0.3, 0.8}, kSupervisorResponding, 17, 0xA5}, 9);
  }
}

// A sentinel per message type, and the refusal check dispatched by the frame's real ID.
void require_refused_as(std::uint32_t id, const hal::CanFrame& frame, DecodeError reason) {
  INFO("message 0x" << std::hex << id << ", expected " << to_string(reason) << ", got "
                    << to_string(check(frame, id)));
  REQUIRE(check(frame, id) == reason);
  std::uint8_t counter = 0xAA;
  switch (id) {
    case kPolicyCommandId: {
      PolicyCommand out{{0.123, 0.456}};
      REQUIRE(decode(frame, out, counter) == base::Status::invalid_argument);
      REQUIRE((out.action.a1 == 0.123 && out.action.a2 == 0.456));
      break;
    }
    case kTestTriggerId: {
      TestTrigger out{true};
      REQUIRE(decode(frame, out, counter) == base::Status::invalid_argument);
      REQUIRE(out.manual_trigger);
      break;
    }
    case kVehicleStatusId: {
      hal::VehicleStatus out{1.5, 2.5, 3.5};
      REQUIRE(decode(frame, out, counter) == base::Status::invalid_argument);
      REQUIRE((out.speed_mps == 1.5 && out.yaw_rate_radps == 2.5 && out.steering_angle_rad == 3.5));
      break;
    }
    case kErmStatusId: {
      ErmStatus out{1, 7, 2.5, 1.5, true, 3, 4};
      REQUIRE(decode(frame, out, counter) == base::Status::invalid_argument);
      REQUIRE((out.supervisor_state == 1 && out.response_step == 7 && out.error == 2.5 && out.margin == 1.5));
      REQUIRE((out.detector_armed && out.faults == 3 && out.deadline_misses == 4));
      break;
    }
    default: {
      ActuatorCommand out{{0.123, 0.456}, 1, 7};
      REQUIRE(decode(frame, out, counter) == base::Status::invalid_argument);
      REQUIRE((out.action.a1 == 0.123 && out.action.a2 == 0.456));
      REQUIRE((out.supervisor_state == 1 && out.response_step == 7));
      break;
    }
  }
  REQUIRE(counter == 0xAA);
}

constexpr std::array<std::uint32_t, 5> kIds{kPolicyCommandId, kTestTriggerId, kActuatorCommandId, kVehicleStatusId, kErmStatusId};

}  // namespace

// ---------------------------------------------------------------------------------------------
// CRC-8 SAE J1850

TEST_CASE("CRC-8 SAE J1850: the catalogue check value and AUTOSAR's published check values") {
  REQUIRE(crc8_sae_j1850(bytes_of("123456789")) == 0x4B);
  struct Vector {
    Bytes data;
    std::uint8_t crc;
  };
  const std::vector<Vector> autosar{
      // AUTOSAR SWS CRC Library, CRC8 (SAE J1850) check values
      {{0x00, 0x00, 0x00, 0x00}, 0x59},
      {{0xF2, 0x01, 0x83}, 0x37},
      {{0x0F, 0xAA, 0x00, 0x55}, 0x79},
      {{0x00, 0xFF, 0x55, 0x11}, 0xB8},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB},
      {{0x92, 0x6B, 0x55}, 0x8C},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74},
  };
  for (const Vector& v : autosar) {
    REQUIRE(crc8_sae_j1850(v.data) == v.crc);
    REQUIRE(reference_crc8(v.data) == v.crc);  // the test's own reference agrees with AUTOSAR too
  }
  REQUIRE(crc8_sae_j1850({}) == 0x00);  // nothing: the initial value undone by the final XOR
}

TEST_CASE("CRC-8: the incremental form equals one pass, split anywhere") {
  base::SplitMix64 rng(0xC0DEC);
  for (int trial = 0; trial < 200; ++trial) {
    Bytes data(rng.next() % 24);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng.next());
    const std::uint8_t whole = reference_crc8(data);
    REQUIRE(crc8_sae_j1850(data) == whole);
    for (std::size_t split = 0; split <= data.size(); ++split) {
      const std::span<const std::uint8_t> all(data);
      REQUIRE(crc8_sae_j1850(all.subspan(split), crc8_sae_j1850(all.first(split))) == whole);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Messages

TEST_CASE("PolicyCommand: a frame written out by hand") {
  // a1 = 0.25 -> 16383.75 -> rounds to 16384 = 0x4000 (truncation would give 0x3FFF);
  // a2 = 0.75 -> 49151.25 -> 49151 = 0xBFFF. CRC over 10 01 | 00 40 FF BF 00 00 05, computed
  // bit by bit outside this code base: 0xD9.
  const hal::CanFrame frame = encode(PolicyCommand{{0.25, 0.75}}, 5);
  REQUIRE(frame.id == 0x110);
  REQUIRE_FALSE(frame.extended_id);
  REQUIRE_FALSE(frame.fd);
  REQUIRE_FALSE(frame.bit_rate_switch);
  REQUIRE(frame.length == 8);
  const std::array<std::uint8_t, 8> expected{0x00, 0x40, 0xFF, 0xBF, 0x00, 0x00, 0x05, 0xD9};
  for (std::size_t i = 0; i < 8; ++i) {
    INFO("byte " << i);
    REQUIRE(frame.data[i] == expected[i]);
  }
  for (std::size_t i = 8; i < frame.data.size(); ++i) REQUIRE(frame.data[i] == 0);
  REQUIRE(reference_crc8({0x10, 0x01, 0x00, 0x40, 0xFF, 0xBF, 0x00, 0x00, 0x05}) == 0xD9);
  // The data ID goes low byte first: the other order would give another CRC.
  REQUIRE(reference_crc8({0x01, 0x10, 0x00, 0x40, 0xFF, 0xBF, 0x00, 0x00, 0x05}) != 0xD9);

  PolicyCommand out;
  std::uint8_t counter = 0xFF;
  REQUIRE(decode(frame, out, counter) == base::Status::ok);
  REQUIRE(counter == 5);
  REQUIRE(out.action.a1 == 16384.0 / 65535.0);
  REQUIRE(out.action.a2 == 49151.0 / 65535.0);
}

TEST_CASE("TestTrigger and ActuatorCommand: bytes where the layout puts them") {
  const hal::CanFrame trigger = encode(TestTrigger{true}, 0x1C);  // counter 28 -> 12
  REQUIRE(trigger.id == 0x111);
  REQUIRE(trigger.length == 8);
  const std::array<std::uint8_t, 7> trigger_bytes{0x01, 0, 0, 0, 0, 0, 0x0C};
  for (std::size_t i = 0; i < 7; ++i) REQUIRE(trigger.data[i] == trigger_bytes[i]);
  REQUIRE(trigger.data[7] == reference_message_crc(trigger));
  REQUIRE(encode(TestTrigger{false}, 0).data[0] == 0x00);

  // a1 = 1 -> 0xFFFF, a2 = 0 -> 0x0000, responding (1) and step 30 (<< 2) in byte 4, frame 0xC3
  // echoed in byte 5, counter 15.
  const hal::CanFrame actuator = encode(ActuatorCommand{{1.0, 0.0}, 1, 30, 0xC3}, 15);
  REQUIRE(actuator.id == 0x120);
  const std::array<std::uint8_t, 7> actuator_bytes{0xFF, 0xFF, 0x00, 0x00, 0x79, 0xC3, 0x0F};
  for (std::size_t i = 0; i < 7; ++i) REQUIRE(actuator.data[i] == actuator_bytes[i]);
  REQUIRE(actuator.data[7] == reference_message_crc(actuator));

  // The default ActuatorCommand is the safe one: full brake, straight, failsafe.
  const hal::CanFrame safe = encode(ActuatorCommand{}, 0);
  const std::array<std::uint8_t, 6> safe_bytes{0x00, 0x00, 0x00, 0x80, 0x02, 0x00};
  for (std::size_t i = 0; i < 6; ++i) REQUIRE(safe.data[i] == safe_bytes[i]);
}

TEST_CASE("round trips over many actions stay within half a quantisation step of the sanitised action") {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> values{0.0, 1.0, 0.5, -0.0, 1.0 / 65535.0, 0.5 / 65535.0, 1.0 - 0.5 / 65535.0,
                             kNaN, kInf, -kInf, -0.3, 1.7, 1e-300, std::nextafter(1.0, 0.0)};
  for (int i = 0; i <= 256; ++i) values.push_back(i / 256.0);
  base::SplitMix64 rng(42);
  for (int i = 0; i < 500; ++i) values.push_back(rng.uniform() * 1.4 - 0.2);

  std::uint8_t sent_counter = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double a1 = values[i];
    const double a2 = values[(i * 7 + 3) % values.size()];
    CAPTURE(a1, a2);
    const double want1 = sanitised_a1(a1);
    const double want2 = sanitised_a2(a2);

    PolicyCommand policy;
    std::uint8_t counter = 0xFF;
    REQUIRE(decode(encode(PolicyCommand{{a1, a2}}, sent_counter), policy, counter) == base::Status::ok);
    REQUIRE(counter == sent_counter % 16);
    REQUIRE(std::abs(policy.action.a1 - want1) <= kHalfStep + kSlack);
    REQUIRE(std::abs(policy.action.a2 - want2) <= kHalfStep + kSlack);

    ActuatorCommand actuator;
    const auto state = static_cast<std::uint8_t>(i % 3);
    const auto step = static_cast<std::uint8_t>(i % 31);
    const auto echo = static_cast<std::uint8_t>(i * 37);
    REQUIRE(decode(encode(ActuatorCommand{{a1, a2}, state, step, echo}, sent_counter), actuator, counter) ==
            base::Status::ok);
    REQUIRE(actuator.frame_echo == echo);
    REQUIRE(std::abs(actuator.action.a1 - want1) <= kHalfStep + kSlack);
    REQUIRE(std::abs(actuator.action.a2 - want2) <= kHalfStep + kSlack);
    REQUIRE(actuator.supervisor_state == state);
    REQUIRE(actuator.response_step == step);
    sent_counter = static_cast<std::uint8_t>(sent_counter + 7);  // wraps past 255 too
  }

  // The ends and the safe values are exact; NaN becomes full brake and (almost) straight.
  PolicyCommand out;
  std::uint8_t counter = 0;
  REQUIRE(decode(encode(PolicyCommand{{0.0, 1.0}}, 0), out, counter) == base::Status::ok);
  REQUIRE((out.action.a1 == 0.0 && out.action.a2 == 1.0));
  REQUIRE(decode(encode(PolicyCommand{{kNaN, kNaN}}, 0), out, counter) == base::Status::ok);
  REQUIRE(out.action.a1 == 0.0);
  REQUIRE(out.action.a2 == 32768.0 / 65535.0);  // 0.5 is not a u16 step: nearest is 32768
}

TEST_CASE("counters are sent mod 16, triggers both ways, out-of-domain actuator fields clamped") {
  for (unsigned c = 0; c < 256; ++c) {
    TestTrigger out;
    std::uint8_t counter = 0xFF;
    const auto sent = static_cast<std::uint8_t>(c);
    REQUIRE(decode(encode(TestTrigger{c % 2 == 1}, sent), out, counter) == base::Status::ok);
    REQUIRE(counter == c % 16);
    REQUIRE(out.manual_trigger == (c % 2 == 1));
  }
  ActuatorCommand out;
  std::uint8_t counter = 0;
  REQUIRE(decode(encode(ActuatorCommand{{0.5, 0.5}, 7, 200}, 3), out, counter) == base::Status::ok);
  REQUIRE(out.supervisor_state == kSupervisorFailsafe);
  REQUIRE(out.response_step == kMaxResponseStep);
}

TEST_CASE("decoders refuse frames that are not exactly right and leave their outputs untouched") {
  for (const std::uint32_t id : kIds) {
    CAPTURE(id);
    const hal::CanFrame good = sample_frame(id);
    REQUIRE(check(good, id) == DecodeError::none);

    hal::CanFrame f = good;
    f.id = id == kPolicyCommandId ? kActuatorCommandId : kPolicyCommandId;
    REQUIRE(check(f, id) == DecodeError::wrong_id);
    f = good;
    f.extended_id = true;
    require_refused_as(id, f, DecodeError::extended_id);
    f = good;
    f.fd = true;
    require_refused_as(id, f, DecodeError::not_classic);
    f = good;
    f.bit_rate_switch = true;
    require_refused_as(id, f, DecodeError::not_classic);
    for (const std::uint8_t length : std::array<std::uint8_t, 6>{0, 1, 7, 9, 12, 64}) {
      f = good;
      f.length = length;
      require_refused_as(id, f, DecodeError::wrong_length);
    }
    f = good;
    f.data[7] = static_cast<std::uint8_t>(f.data[7] + 1);
    require_refused_as(id, f, DecodeError::crc_mismatch);
    for (int bit = 4; bit < 8; ++bit) {
      f = good;
      f.data[6] = static_cast<std::uint8_t>(f.data[6] | (1U << bit));
      reseal(f);
      require_refused_as(id, f, DecodeError::counter_high_nibble);
    }
    REQUIRE(check(good, 0x7FF) == DecodeError::unknown_message);

    // Bytes past the 8 the bus carries are not the message's: ignored.
    f = good;
    f.data[8] = 0xFF;
    f.data[63] = 0x55;
    REQUIRE(check(f, id) == DecodeError::none);
  }
  // A decoder refuses the other messages (by ID) too.
  PolicyCommand policy{{0.123, 0.456}};
  std::uint8_t counter = 0xAA;
  REQUIRE(decode(sample_frame(kActuatorCommandId), policy, counter) == base::Status::invalid_argument);
  REQUIRE((policy.action.a1 == 0.123 && counter == 0xAA));
}

TEST_CASE("decoders refuse non-zero reserved bits and out-of-range values") {
  for (const std::size_t byte : std::array<std::size_t, 2>{4, 5}) {
    for (int bit = 0; bit < 8; ++bit) {
      hal::CanFrame f = sample_frame(kPolicyCommandId);
      f.data[byte] = static_cast<std::uint8_t>(1U << bit);
      reseal(f);
      require_refused_as(kPolicyCommandId, f, DecodeError::reserved_not_zero);
    }
  }
  for (std::size_t byte = 0; byte < 6; ++byte) {
    for (int bit = byte == 0 ? 1 : 0; bit < 8; ++bit) {
      hal::CanFrame f = sample_frame(kTestTriggerId);
      f.data[byte] = static_cast<std::uint8_t>(f.data[byte] | (1U << bit));
      reseal(f);
      require_refused_as(kTestTriggerId, f, DecodeError::reserved_not_zero);
    }
  }
  // Byte 4: state (bits 0..1) 3, or step (bits 2..6) 31, is out of range; bit 7 is reserved.
  for (const std::uint8_t byte4 : std::array<std::uint8_t, 4>{3, 31 << 2, (31 << 2) | 3, 0x7F}) {
    hal::CanFrame f = sample_frame(kActuatorCommandId);
    f.data[4] = byte4;
    reseal(f);
    require_refused_as(kActuatorCommandId, f, DecodeError::value_out_of_range);
  }
  hal::CanFrame reserved = sample_frame(kActuatorCommandId);
  reserved.data[4] |= 0x80;
  reseal(reserved);
  require_refused_as(kActuatorCommandId, reserved, DecodeError::reserved_not_zero);
  // The edges themselves are fine, and byte 5 (the echo) takes any value.
  hal::CanFrame f = sample_frame(kActuatorCommandId);
  f.data[4] = 2 | (30 << 2);
  f.data[5] = 0xFF;
  reseal(f);
  REQUIRE(check(f, kActuatorCommandId) == DecodeError::none);
}

TEST_CASE("every single flipped bit of a valid frame is refused") {
  for (const std::uint32_t id : kIds) {
    const hal::CanFrame good = sample_frame(id);
    for (std::size_t byte = 0; byte < 8; ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        CAPTURE(id, byte, bit);
        hal::CanFrame f = good;
        f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ (1U << bit));
        // CRC-8 with a polynomial of more than one term catches every single-bit error.
        require_refused_as(id, f, DecodeError::crc_mismatch);
      }
    }
  }
}

TEST_CASE("a frame moved to another of our IDs fails its CRC there") {
  for (const std::uint32_t from : kIds) {
    for (const std::uint32_t to : kIds) {
      if (from == to) continue;
      CAPTURE(from, to);
      for (std::uint8_t counter = 0; counter < 16; ++counter) {
        hal::CanFrame f = sample_frame(from);
        f.data[6] = counter;  // 16 different CRCs per pair, none may verify on the other ID
        reseal(f);
        REQUIRE(check(f, from) == DecodeError::none);
        f.id = to;
        require_refused_as(to, f, DecodeError::crc_mismatch);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Alive counter

TEST_CASE("alive counter check: wrap-around, repeats, gaps, re-synchronisation, reset") {
  AliveCounterCheck check_counter;  // max_delta 2
  REQUIRE(check_counter.max_delta() == 2);
  REQUIRE(check_counter.check(14) == CounterVerdict::initial);
  REQUIRE(check_counter.check(15) == CounterVerdict::ok);
  REQUIRE(check_counter.check(0) == CounterVerdict::ok);  // 15 -> 0 wraps
  REQUIRE(check_counter.check(0) == CounterVerdict::repeated);
  REQUIRE(check_counter.check(0) == CounterVerdict::repeated);        // a frozen sender stays refused
  REQUIRE(check_counter.check(1) == CounterVerdict::ok);              // the repeat did not move the reference
  REQUIRE(check_counter.check(3) == CounterVerdict::ok_some_lost);    // gap of 2: one frame lost
  REQUIRE(check_counter.check(6) == CounterVerdict::wrong_sequence);  // gap of 3 > max_delta
  REQUIRE(check_counter.check(7) == CounterVerdict::ok);              // re-synchronised on 6
  REQUIRE(check_counter.check(7) == CounterVerdict::repeated);
  REQUIRE(check_counter.check(15) == CounterVerdict::wrong_sequence);
  REQUIRE(check_counter.check(1) == CounterVerdict::ok_some_lost);    // 15 -> 1 across the wrap
  REQUIRE(check_counter.check(0) == CounterVerdict::wrong_sequence);  // backwards = delta 15
  REQUIRE(check_counter.check(1) == CounterVerdict::ok);
  check_counter.reset();
  REQUIRE(check_counter.check(1) == CounterVerdict::initial);  // even the same counter again
  REQUIRE(check_counter.check(2) == CounterVerdict::ok);

  AliveCounterCheck tolerant(3);
  REQUIRE(tolerant.check(0) == CounterVerdict::initial);
  REQUIRE(tolerant.check(3) == CounterVerdict::ok_some_lost);  // gap of 3 allowed now
  REQUIRE(tolerant.check(7) == CounterVerdict::wrong_sequence);

  REQUIRE(tolerant.check(0x17) == CounterVerdict::repeated);  // 23 mod 16 = 7
  REQUIRE(tolerant.check(0x28) == CounterVerdict::ok);        // 40 mod 16 = 8

  REQUIRE(AliveCounterCheck(0).max_delta() == 1);
  REQUIRE(AliveCounterCheck(16).max_delta() == 15);
  REQUIRE(AliveCounterCheck(255).max_delta() == 15);
}

TEST_CASE("alive counter check: every (last, next, max_delta) against the definition") {
  for (int max_delta = 1; max_delta <= 15; ++max_delta) {
    for (int last = 0; last < 16; ++last) {
      for (int next = 0; next < 16; ++next) {
        CAPTURE(max_delta, last, next);
        AliveCounterCheck c(static_cast<std::uint8_t>(max_delta));
        REQUIRE(c.check(static_cast<std::uint8_t>(last)) == CounterVerdict::initial);
        const int delta = ((next - last) % 16 + 16) % 16;
        const CounterVerdict want = delta == 0           ? CounterVerdict::repeated
                                    : delta == 1         ? CounterVerdict::ok
                                    : delta <= max_delta ? CounterVerdict::ok_some_lost
                                                         : CounterVerdict::wrong_sequence;
        REQUIRE(c.check(static_cast<std::uint8_t>(next)) == want);
        // Whatever the verdict the reference is now `next` (a repeat has next == last), so
        // accepted or re-synchronised, the sequence goes on from there.
        REQUIRE(c.check(static_cast<std::uint8_t>((next + 1) % 16)) == CounterVerdict::ok);
      }
    }
  }
}

TEST_CASE("accepted(): initial, ok and ok_some_lost only") {
  STATIC_REQUIRE(accepted(CounterVerdict::initial));
  STATIC_REQUIRE(accepted(CounterVerdict::ok));
  STATIC_REQUIRE(accepted(CounterVerdict::ok_some_lost));
  STATIC_REQUIRE_FALSE(accepted(CounterVerdict::repeated));
  STATIC_REQUIRE_FALSE(accepted(CounterVerdict::wrong_sequence));
}

TEST_CASE("alive counter sender: 0..15 and round again, and its receiver agrees") {
  AliveCounter sender;
  AliveCounterCheck receiver;
  for (int i = 0; i < 40; ++i) {
    const std::uint8_t counter = sender.next();
    REQUIRE(counter == i % 16);
    PolicyCommand out;
    std::uint8_t received = 0xFF;
    REQUIRE(decode(encode(PolicyCommand{}, counter), out, received) == base::Status::ok);
    REQUIRE(receiver.check(received) == (i == 0 ? CounterVerdict::initial : CounterVerdict::ok));
  }
}

TEST_CASE("names of errors and verdicts are distinct and never null") {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(DecodeError::value_out_of_range); ++e) {
    const char* name = to_string(static_cast<DecodeError>(e));
    REQUIRE(name != nullptr);
    names.insert(name);
  }
  REQUIRE(names.size() == 10);
  names.clear();
  for (int v = 0; v <= static_cast<int>(CounterVerdict::wrong_sequence); ++v) {
    names.insert(to_string(static_cast<CounterVerdict>(v)));
  }
  REQUIRE(names.size() == 5);
  REQUIRE(std::string(to_string(DecodeError::crc_mismatch)) == "crc_mismatch");
  REQUIRE(std::string(to_string(CounterVerdict::ok_some_lost)) == "ok_some_lost");
}

TEST_CASE("encoding, decoding and the counter check allocate nothing") {
  AliveCounter sender;
  AliveCounterCheck receiver;
  PolicyCommand policy;
  TestTrigger trigger;
  ActuatorCommand actuator;
  std::uint8_t counter = 0;
  int accepted_frames = 0;
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    const std::uint8_t c = sender.next();
    accepted_frames += decode(encode(PolicyCommand{{0.1 * (i % 10), 0.5}}, c), policy, counter) ==
                       base::Status::ok;
    accepted_frames += decode(encode(TestTrigger{i % 2 == 0}, c), trigger, counter) == base::Status::ok;
    accepted_frames += decode(encode(ActuatorCommand{}, c), actuator, counter) == base::Status::ok;
    accepted_frames += accepted(receiver.check(counter)) ? 1 : 0;
  }
  REQUIRE(scope.allocations() == 0);
  REQUIRE(accepted_frames == 400);
}

// ---------------------------------------------------------------------------------------------
// erm.dbc against the code

namespace {

struct DbcSignal {
  std::string name;
  int start_bit = 0;
  int length = 0;
  char byte_order = '?';  // '1' Intel, '0' Motorola
  char sign = '?';
  double factor = 0, offset = 0, min = 0, max = 0;
  std::string receivers;
};

struct DbcMessage {
  std::uint32_t id = 0;
  std::string name;
  int dlc = 0;
  std::string sender;
  std::vector<DbcSignal> signals;
};

struct Dbc {
  std::string nodes;
  std::vector<DbcMessage> messages;
  std::map<std::string, std::map<int, std::string>> value_tables;  // "id signal" -> value -> name
};

// Just enough of the DBC grammar for BU_, BO_, SG_ and VAL_; a line that starts like one of those
// but does not parse fails the test, so a typo in the file cannot slip through unread.
Dbc parse_dbc(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  const std::regex bu(R"(^BU_:\s*(.*?)\s*$)");
  const std::regex bo(R"(^BO_ (\d+) (\w+): (\d+) (\w+)\s*$)");
  const std::regex sg(
      R"(^\s+SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([-+0-9.eE]+),([-+0-9.eE]+)\) \[([-+0-9.eE]+)\|([-+0-9.eE]+)\] "[^"]*" (.+?)\s*$)");
  const std::regex sg_start(R"(^\s*SG_ )");
  const std::regex val(R"(^VAL_ (\d+) (\w+) (.*);\s*$)");
  const std::regex val_pair(R"re((\d+) "([^"]*)")re");
  Dbc dbc;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    INFO(line);
    if (line.rfind("BU_:", 0) == 0) {
      REQUIRE(std::regex_match(line, m, bu));
      dbc.nodes = m[1];
    } else if (line.rfind("BO_ ", 0) == 0) {
      REQUIRE(std::regex_match(line, m, bo));
      DbcMessage message;
      message.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      message.name = m[2];
      message.dlc = std::stoi(m[3]);
      message.sender = m[4];
      dbc.messages.push_back(message);
    } else if (std::regex_search(line, sg_start)) {
      REQUIRE(std::regex_match(line, m, sg));
      REQUIRE_FALSE(dbc.messages.empty());
      DbcSignal s;
      s.name = m[1];
      s.start_bit = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.byte_order = m[4].str()[0];
      s.sign = m[5].str()[0];
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.min = std::stod(m[8]);
      s.max = std::stod(m[9]);
      s.receivers = m[10];
      dbc.messages.back().signals.push_back(s);
    } else if (line.rfind("VAL_ ", 0) == 0) {
      REQUIRE(std::regex_match(line, m, val));
      auto& table = dbc.value_tables[m[1].str() + " " + m[2].str()];
      const std::string pairs = m[3];
      for (auto it = std::sregex_iterator(pairs.begin(), pairs.end(), val_pair); it != std::sregex_iterator(); ++it) {
        table[std::stoi((*it)[1])] = (*it)[2];
      }
    }
  }
  return dbc;
}

// An Intel (little-endian) signal's raw value, the way a DBC tool extracts it.
std::uint64_t extract_raw(const hal::CanFrame& frame, const DbcSignal& s) {
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | frame.data[static_cast<std::size_t>(i)];
  const std::uint64_t mask = s.length == 64 ? ~0ULL : (1ULL << s.length) - 1;
  return (word >> s.start_bit) & mask;
}

void insert_raw(hal::CanFrame& frame, const DbcSignal& s, std::uint64_t raw) {
  for (int k = 0; k < s.length; ++k) {
    const int bit = s.start_bit + k;
    const auto byte = static_cast<std::size_t>(bit / 8);
    const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
    if (((raw >> k) & 1U) != 0) {
      frame.data[byte] = static_cast<std::uint8_t>(frame.data[byte] | mask);
    } else {
      frame.data[byte] = static_cast<std::uint8_t>(frame.data[byte] & ~mask);
    }
  }
}

double physical(const hal::CanFrame& frame, const DbcSignal& s) {
  const std::uint64_t raw = extract_raw(frame, s);
  const bool negative = s.sign == '-' && ((raw >> (s.length - 1)) & 1U) != 0;  // two's complement
  const double value = negative ? static_cast<double>(raw) - std::ldexp(1.0, s.length) : static_cast<double>(raw);
  return value * s.factor + s.offset;
}

const DbcMessage& message_with_id(const Dbc& dbc, std::uint32_t id) {
  for (const DbcMessage& message : dbc.messages) {
    if (message.id == id) return message;
  }
  FAIL("no BO_ with id " << id);
  return dbc.messages.front();
}

// What each DBC signal of `frame` must read, by name, for the message the frame was encoded from.
void require_signals(const DbcMessage& message, const hal::CanFrame& frame, const std::map<std::string, double>& want,
                     double tolerance) {
  std::set<std::string> seen;
  for (const DbcSignal& s : message.signals) {
    INFO(message.name << "." << s.name);
    REQUIRE(want.count(s.name) == 1);
    REQUIRE(std::abs(physical(frame, s) - want.at(s.name)) <= tolerance);
    seen.insert(s.name);
  }
  REQUIRE(seen.size() == want.size());  // no signal missing from the DBC
}

}  // namespace

TEST_CASE("erm.dbc: nodes, messages, IDs, DLC and signal formats agree with the codec") {
  const Dbc dbc = parse_dbc(ERM_DBC_PATH);
  REQUIRE(dbc.nodes == "POLICY ERM TESTER ACTUATORS VEHICLE");
  REQUIRE(dbc.messages.size() == 5);
  const std::map<std::uint32_t, std::pair<std::string, std::string>> expected{
      {kPolicyCommandId, {"PolicyCommand", "POLICY"}},
      {kTestTriggerId, {"TestTrigger", "TESTER"}},
      {kActuatorCommandId, {"ActuatorCommand", "ERM"}},
      {kVehicleStatusId, {"VehicleStatus", "VEHICLE"}},
      {kErmStatusId, {"ErmStatus", "ERM"}},
  };
  struct Scaled {
    char sign;
    double factor, min, max;
  };
  const std::map<std::string, Scaled> scaled_signals{
      // 16-bit physical values of VehicleStatus
      {"Speed", {'+', kSpeedResolution_mps, 0.0, 655.35}},
      {"YawRate", {'-', kAngleResolution_rad, -3.2768, 3.2767}},
      {"SteeringAngle", {'-', kAngleResolution_rad, -3.2768, 3.2767}},
  };
  const std::map<std::string, std::pair<int, double>> integer_signals{
      // name -> length, max
      {"ManualTrigger", {1, 1}},
      {"SupervisorState", {2, kSupervisorFailsafe}},
      {"ResponseStep", {5, kMaxResponseStep}},
      {"FrameEcho", {8, 255}},
      {"AliveCounter", {4, 15}},
      {"Crc", {8, 255}},
  };
  // ErmStatus packs its small fields into bits: its own table (name -> start, length, sign, factor, min, max).
  struct Layout {
    int start, length;
    char sign;
    double factor, min, max;
  };
  const std::map<std::string, Layout> erm_status{
      {"ErrorEt", {0, 16, '+', kErrorResolution, 0.0, (kErrorNotAvailable - 1) * kErrorResolution}},
      {"DetectionMargin", {16, 16, '-', kErrorResolution, -32767 * kErrorResolution, 32767 * kErrorResolution}},
      {"SupervisorState", {32, 2, '+', 1.0, 0.0, kSupervisorFailsafe}},
      {"ResponseStep", {34, 5, '+', 1.0, 0.0, kMaxResponseStep}},
      {"DetectorArmed", {39, 1, '+', 1.0, 0.0, 1.0}},
      {"Faults", {40, 4, '+', 1.0, 0.0, kFaultMask}},
      {"DeadlineMisses", {44, 4, '+', 1.0, 0.0, 15.0}},
      {"AliveCounter", {48, 4, '+', 1.0, 0.0, 15.0}},
      {"Crc", {56, 8, '+', 1.0, 0.0, 255.0}},
  };
  for (const DbcMessage& message : dbc.messages) {
    INFO(message.name);
    REQUIRE(expected.count(message.id) == 1);
    if (message.id == kErmStatusId) {
      REQUIRE(message.name == "ErmStatus");
      REQUIRE(message.signals.size() == erm_status.size());
      for (const DbcSignal& s : message.signals) {
        INFO(s.name);
        REQUIRE(erm_status.count(s.name) == 1);
        const Layout& want = erm_status.at(s.name);
        REQUIRE((s.start_bit == want.start && s.length == want.length && s.sign == want.sign && s.byte_order == '1'));
        REQUIRE((s.factor == want.factor && s.min == want.min && s.max == want.max && s.offset == 0.0));
        REQUIRE(s.receivers == "Vector__XXX");
      }
      continue;
    }
    REQUIRE(message.name == expected.at(message.id).first);
    REQUIRE(message.sender == expected.at(message.id).second);
    REQUIRE(message.dlc == kMessageLength);
    std::uint64_t used = 0;
    for (const DbcSignal& s : message.signals) {
      INFO(s.name);
      REQUIRE(s.byte_order == '1');
      REQUIRE(s.sign == (scaled_signals.count(s.name) ? scaled_signals.at(s.name).sign : '+'));
      REQUIRE(s.offset == 0.0);
      REQUIRE(s.start_bit >= 0);
      REQUIRE(s.start_bit + s.length <= 64);
      const std::uint64_t bits = ((s.length == 64 ? 0ULL : 1ULL << s.length) - 1) << s.start_bit;
      REQUIRE((used & bits) == 0);  // signals do not overlap
      used |= bits;
      REQUIRE(s.receivers == (message.id == kActuatorCommandId ? "ACTUATORS" : "ERM"));
      if (s.name == "A1" || s.name == "A2") {
        REQUIRE(s.length == 16);
        REQUIRE(std::abs(s.factor * 65535.0 - 1.0) < 1e-12);
        REQUIRE((s.min == 0.0 && s.max == 1.0));
      } else if (scaled_signals.count(s.name)) {
        const Scaled& want = scaled_signals.at(s.name);
        REQUIRE(s.length == 16);
        REQUIRE(s.factor == want.factor);
        REQUIRE((s.min == want.min && s.max == want.max));
      } else {
        REQUIRE(integer_signals.count(s.name) == 1);
        REQUIRE(s.length == integer_signals.at(s.name).first);
        REQUIRE(s.factor == 1.0);
        REQUIRE(s.min == 0.0);
        REQUIRE(s.max == integer_signals.at(s.name).second);
      }
    }
  }
  // The E2E signals sit where the codec puts them in every message.
  for (const std::uint32_t id : kIds) {
    for (const DbcSignal& s : message_with_id(dbc, id).signals) {
      if (s.name == "AliveCounter") {
        REQUIRE(s.start_bit == kAliveCounterByte * 8);
      }
      if (s.name == "Crc") {
        REQUIRE(s.start_bit == kCrcByte * 8);
      }
    }
  }
  const auto& states = dbc.value_tables.at(std::to_string(kActuatorCommandId) + " SupervisorState");
  REQUIRE(states == std::map<int, std::string>{{kSupervisorMonitoring, "monitoring"},
                                               {kSupervisorResponding, "responding"},
                                               {kSupervisorFailsafe, "failsafe"}});
}

TEST_CASE("erm.dbc: its signals read back what the encoder wrote") {
  const Dbc dbc = parse_dbc(ERM_DBC_PATH);
  const DbcMessage& policy = message_with_id(dbc, kPolicyCommandId);
  const DbcMessage& trigger = message_with_id(dbc, kTestTriggerId);
  const DbcMessage& actuator = message_with_id(dbc, kActuatorCommandId);
  // DBC factor 0.0000152590218967 vs the exact 1/65535: 65535 x 3e-17 of difference, negligible.
  const double tolerance = kHalfStep + 1e-9;
  const std::vector<std::array<double, 2>> actions{{0.0, 1.0}, {0.3, 0.8}, {0.77, 0.12}, {1.0, 0.5}};
  std::uint8_t counter = 0;
  for (const auto& a : actions) {
    const hal::CanFrame p = encode(PolicyCommand{{a[0], a[1]}}, counter);
    require_signals(policy, p, {{"A1", a[0]}, {"A2", a[1]}, {"AliveCounter", counter}, {"Crc", p.data[7]}},
                    tolerance);
    const auto state = static_cast<std::uint8_t>(counter % 3);
    const auto step = static_cast<std::uint8_t>(counter * 2);  // 0, 10, 20, 30
    const auto echo = static_cast<std::uint8_t>(counter * 51);
    const hal::CanFrame c = encode(ActuatorCommand{{a[0], a[1]}, state, step, echo}, counter);
    require_signals(actuator, c,
                    {{"A1", a[0]}, {"A2", a[1]}, {"SupervisorState", state}, {"ResponseStep", step}, {"FrameEcho", echo}, {"AliveCounter", counter}, {"Crc", c.data[7]}},
                    tolerance);
    counter = static_cast<std::uint8_t>(counter + 5);
  }
  for (const bool held : {false, true}) {
    const hal::CanFrame t = encode(TestTrigger{held}, 11);
    require_signals(trigger, t, {{"ManualTrigger", held ? 1.0 : 0.0}, {"AliveCounter", 11}, {"Crc", t.data[7]}}, 0.0);
  }
  // VehicleStatus: signed signals on both sides of zero, and the ends of their ranges.
  const DbcMessage& status = message_with_id(dbc, kVehicleStatusId);
  const std::vector<hal::VehicleStatus> motions{{0.0, 0.0, 0.0}, {5.56, 0.2224, -0.1}, {8.33, -3.2768, 3.2767}, {655.35, 1e-4, -1e-4}};
  for (const hal::VehicleStatus& v : motions) {
    const hal::CanFrame f = encode(v, 7);
    require_signals(status, f,
                    {{"Speed", v.speed_mps}, {"YawRate", v.yaw_rate_radps}, {"SteeringAngle", v.steering_angle_rad}, {"AliveCounter", 7}, {"Crc", f.data[7]}},
                    1e-9);
  }
}

TEST_CASE("ErmStatus: every signal round-trips through the codec and reads the same through erm.dbc") {
  const Dbc dbc = parse_dbc(ERM_DBC_PATH);
  const DbcMessage& dbc_status = message_with_id(dbc, kErmStatusId);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ErmStatus> cases{
      {kSupervisorMonitoring, 0, 7.75, -20.5, false, 0, 0},
      {kSupervisorResponding, 30, 12287.0, 4.25, true, kFaultMask, 15},
      {kSupervisorFailsafe, 1, 0.0, 0.0, false, kFaultFrameStale | kFaultObservation, 9},
      {kSupervisorResponding, 17, 16383.5, 8191.75, true, kFaultVehicleStale, 3},
  };
  std::uint8_t counter = 0;
  for (const ErmStatus& m : cases) {
    const hal::CanFrame f = encode(m, counter);
    ErmStatus out;
    std::uint8_t got_counter = 0;
    REQUIRE(decode(f, out, got_counter) == base::Status::ok);
    CHECK(got_counter == counter);
    CHECK((out.supervisor_state == m.supervisor_state && out.response_step == m.response_step));
    CHECK((out.error == m.error && out.margin == m.margin));  // all on the 0.25 grid: exact
    CHECK((out.detector_armed == m.detector_armed && out.faults == m.faults && out.deadline_misses == m.deadline_misses));
    require_signals(dbc_status, f,
                    {{"ErrorEt", m.error}, {"DetectionMargin", m.margin}, {"SupervisorState", m.supervisor_state}, {"ResponseStep", m.response_step}, {"DetectorArmed", m.detector_armed ? 1.0 : 0.0}, {"Faults", m.faults}, {"DeadlineMisses", m.deadline_misses}, {"AliveCounter", counter}, {"Crc", f.data[7]}},
                    0.0);
    counter = static_cast<std::uint8_t>(counter + 3);
  }
  // No e_t and no margin: the not-available raw values, read back as NaN.
  ErmStatus none{kSupervisorMonitoring, 0, nan, nan, false, 0, 0};
  const hal::CanFrame f = encode(none, 1);
  CHECK((f.data[0] == 0xFF && f.data[1] == 0xFF && f.data[2] == 0x00 && f.data[3] == 0x80));
  ErmStatus out;
  REQUIRE(decode(f, out, counter) == base::Status::ok);
  CHECK((std::isnan(out.error) && std::isnan(out.margin)));
  // Rounded to the 0.25 grid, clamped to the range; a deadline count is sent mod 16.
  REQUIRE(decode(encode(ErmStatus{0, 0, 40.1, -1e9, false, 0, 37}, 2), out, counter) == base::Status::ok);
  CHECK((out.error == 40.0 && out.margin == -32767 * kErrorResolution && out.deadline_misses == 37 % 16));
  // A state of 3 or a step of 31 on the bus is refused.
  hal::CanFrame bad = encode(ErmStatus{}, 4);
  bad.data[4] = 0x03;
  reseal(bad);
  CHECK(check(bad, kErmStatusId) == DecodeError::value_out_of_range);
  bad.data[4] = static_cast<std::uint8_t>(31U << 2);
  reseal(bad);
  CHECK(check(bad, kErmStatusId) == DecodeError::value_out_of_range);
}

TEST_CASE("VehicleStatus: round trip to its resolution, range ends clamped, NaN sent as 0") {
  std::uint8_t counter = 0;
  hal::VehicleStatus out;
  REQUIRE(decode(encode(hal::VehicleStatus{5.555, -0.12345, 0.03456}, 3), out, counter) == base::Status::ok);
  CHECK(counter == 3);
  CHECK(out.speed_mps == Approx(5.56).margin(1e-12));  // to the nearest 0.01 m/s
  CHECK(out.yaw_rate_radps == Approx(-0.1235).margin(1e-12));
  CHECK(out.steering_angle_rad == Approx(0.0346).margin(1e-12));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  REQUIRE(decode(encode(hal::VehicleStatus{-3.0, inf, -inf}, 4), out, counter) == base::Status::ok);
  CHECK(out.speed_mps == 0.0);  // speed is never negative on the bus
  CHECK(out.yaw_rate_radps == Approx(3.2767).margin(1e-12));
  CHECK(out.steering_angle_rad == Approx(-3.2768).margin(1e-12));
  REQUIRE(decode(encode(hal::VehicleStatus{nan, nan, nan}, 5), out, counter) == base::Status::ok);
  CHECK((out.speed_mps == 0.0 && out.yaw_rate_radps == 0.0 && out.steering_angle_rad == 0.0));
  REQUIRE(decode(encode(hal::VehicleStatus{1e9, 0.0, 0.0}, 6), out, counter) == base::Status::ok);
  CHECK(out.speed_mps == Approx(655.35).margin(1e-9));
}

TEST_CASE("erm.dbc: a frame packed from its signals decodes, and every bit outside them is reserved") {
  const Dbc dbc = parse_dbc(ERM_DBC_PATH);
  const auto find = [](const DbcMessage& m, const std::string& name) -> const DbcSignal& {
    for (const DbcSignal& s : m.signals) {
      if (s.name == name) return s;
    }
    FAIL("no signal " << name << " in " << m.name);
    return m.signals.front();
  };
  const auto raw_of = [](const DbcSignal& s, double value) {
    return static_cast<std::uint64_t>(std::llround((value - s.offset) / s.factor));
  };

  // Pack an ActuatorCommand the way a DBC tool would, then decode it with the codec.
  const DbcMessage& actuator = message_with_id(dbc, kActuatorCommandId);
  hal::CanFrame frame;
  frame.id = actuator.id;
  frame.length = static_cast<std::uint8_t>(actuator.dlc);
  insert_raw(frame, find(actuator, "A1"), raw_of(find(actuator, "A1"), 0.25));
  insert_raw(frame, find(actuator, "A2"), raw_of(find(actuator, "A2"), 0.75));
  insert_raw(frame, find(actuator, "SupervisorState"), 1);
  insert_raw(frame, find(actuator, "ResponseStep"), 12);
  insert_raw(frame, find(actuator, "FrameEcho"), 201);
  insert_raw(frame, find(actuator, "AliveCounter"), 6);
  insert_raw(frame, find(actuator, "Crc"), reference_message_crc(frame));
  ActuatorCommand out;
  std::uint8_t counter = 0xFF;
  REQUIRE(decode(frame, out, counter) == base::Status::ok);
  REQUIRE(std::abs(out.action.a1 - 0.25) <= kHalfStep);
  REQUIRE(std::abs(out.action.a2 - 0.75) <= kHalfStep);
  REQUIRE((out.supervisor_state == 1 && out.response_step == 12 && out.frame_echo == 201 && counter == 6));

  // Every bit no DBC signal describes must be 0: setting one (with a valid CRC) is refused.
  for (const DbcMessage& message : dbc.messages) {
    std::uint64_t used = 0;
    for (const DbcSignal& s : message.signals) used |= ((1ULL << s.length) - 1) << s.start_bit;
    int reserved_bits = 0;
    for (int bit = 0; bit < 64; ++bit) {
      if (((used >> bit) & 1U) != 0) continue;
      CAPTURE(message.name, bit);
      hal::CanFrame f = sample_frame(message.id);
      const auto byte = static_cast<std::size_t>(bit / 8);
      f.data[byte] = static_cast<std::uint8_t>(f.data[byte] | (1U << (bit % 8)));
      reseal(f);
      REQUIRE(check(f, message.id) != DecodeError::none);
      ++reserved_bits;
    }
    // Policy: bytes 4-5 + counter nibble; trigger: 7 bits + bytes 1-5 + nibble; actuator: byte
    // 4's bit 7 + nibble; vehicle and erm status: the nibble.
    const int want = message.id == kPolicyCommandId ? 20 : message.id == kTestTriggerId   ? 51
                                                       : message.id == kActuatorCommandId ? 5
                                                                                          : 4;
    REQUIRE(reserved_bits == want);
  }
}
