// libFuzzer target for the CAN codec (runtime/codec/messages.hpp, alive_counter.hpp): firmware
// code whose input is whatever is on the bus. Whatever the frame, the five decoders must not
// crash, read out of bounds or hit undefined behaviour; each accepts exactly the frames check()
// passes and leaves its outputs alone otherwise; an accepted frame re-encodes to the same eight
// bytes (the encoding is a bijection on valid frames: raw integers in, the same raw integers
// out); the alive-counter check agrees with the verdict table of alive_counter.hpp. And in the
// other direction, whatever the values (NaN, infinities, out of range), every encoder's frame
// is one its decoder accepts, with the values sanitised, clamped and rounded as messages.hpp
// says (within half a step of the clamped value).
//
// The first input byte picks a mode:
//   bit 0 = 0  decode: bits 4..7 are the alive checks' max_delta; then frame records
//                {flags u8, id, length u8, data 8 bytes (64 with flag bit 5)}, flags:
//                bit 0 extended, 1 FD, 2 bit rate switch, 3 "reseal": byte 7 is set to the
//                CRC for the frame's id (so the checks after the CRC are reached), 4 the id is
//                a literal u32 LE (else one byte, mod 5, picking one of the five message ids),
//                6 reset the alive checks before this frame.
//   bit 0 = 1  encode: records {message u8 (mod 5), alive counter u8, the message's fields in
//                declaration order: doubles as raw IEEE-754 bits (u64 LE), the rest u8}.
// Seeds (corpus_can_codec/): real frames of every message as the encoders write them, one
// corrupted per check, and encode records with edge values.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "hal/types/action.hpp"
#include "runtime/codec/alive_counter.hpp"
#include "runtime/codec/crc8.hpp"
#include "runtime/codec/messages.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm;
using namespace erm::codec;
using erm::fuzz::Bytes;

constexpr std::array<std::uint32_t, 5> kIds{kPolicyCommandId, kTestTriggerId, kActuatorCommandId, kVehicleStatusId,
                                            kErmStatusId};

// The CRC as README.md defines it, from the public CRC-8: data ID low byte, high byte, bytes 0..6.
std::uint8_t reference_crc(std::uint32_t id, const hal::CanFrame& frame) {
  const std::array<std::uint8_t, 2> data_id{static_cast<std::uint8_t>(id & 0xFF), static_cast<std::uint8_t>((id >> 8) & 0xFF)};
  return crc8_sae_j1850(std::span<const std::uint8_t>(frame.data.data(), kCrcByte), crc8_sae_j1850(data_id));
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The first 8 bytes and the format of two frames agree (bytes past 8 are ignored on the bus).
bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.extended_id == b.extended_id && a.fd == b.fd && a.bit_rate_switch == b.bit_rate_switch &&
         a.length == b.length && std::equal(a.data.begin(), a.data.begin() + kMessageLength, b.data.begin());
}

// An encoder's frame: classic, standard, 8 bytes, zeros past them, accepted by check().
void check_encoded(const hal::CanFrame& f, std::uint32_t id, std::uint8_t counter) {
  ERM_FUZZ_CHECK(f.id == id && !f.extended_id && !f.fd && !f.bit_rate_switch && f.length == kMessageLength);
  ERM_FUZZ_CHECK(std::all_of(f.data.begin() + kMessageLength, f.data.end(), [](std::uint8_t b) { return b == 0; }));
  ERM_FUZZ_CHECK(check(f, id) == DecodeError::none);
  ERM_FUZZ_CHECK(f.data[kAliveCounterByte] == (counter & 0x0F));
  ERM_FUZZ_CHECK(f.data[kCrcByte] == reference_crc(id, f));
}

// |decoded - expected| within half a quantisation step (and a rounding error of the division).
bool within_half_step(double decoded, double expected, double step) {
  return std::fabs(decoded - expected) <= step * (0.5 + 1e-9);
}

bool same_action(const hal::Action& a, const hal::Action& b) { return same_bits(a.a1, b.a1) && same_bits(a.a2, b.a2); }

// ---- decode -----------------------------------------------------------------------------------

// One message type: decode must agree with check(), leave outputs alone on refusal, and an
// accepted frame must re-encode to itself.
template <class Message>
bool decode_one(const hal::CanFrame& frame, std::uint32_t id, const Message& sentinel, bool (*same)(const Message&, const Message&),
                std::uint8_t& counter_out) {
  Message out = sentinel;
  std::uint8_t counter = 0xA5;
  const base::Status status = decode(frame, out, counter);
  const DecodeError reason = check(frame, id);
  ERM_FUZZ_CHECK((status == base::Status::ok) == (reason == DecodeError::none));
  ERM_FUZZ_CHECK(status == base::Status::ok || status == base::Status::invalid_argument);
  const char* text = to_string(reason);
  ERM_FUZZ_CHECK(text != nullptr && std::strcmp(text, "unknown") != 0);
  if (status != base::Status::ok) {
    ERM_FUZZ_CHECK(counter == 0xA5 && same(out, sentinel));
    return false;
  }
  ERM_FUZZ_CHECK(frame.id == id && !frame.extended_id && !frame.fd && !frame.bit_rate_switch && frame.length == kMessageLength);
  ERM_FUZZ_CHECK(counter <= 15 && counter == frame.data[kAliveCounterByte]);
  const hal::CanFrame again = encode(out, counter);
  ERM_FUZZ_CHECK(same_frame(again, frame));
  counter_out = counter;
  return true;
}

bool same_policy(const PolicyCommand& a, const PolicyCommand& b) { return same_action(a.action, b.action); }
bool same_trigger(const TestTrigger& a, const TestTrigger& b) { return a.manual_trigger == b.manual_trigger; }
bool same_actuator(const ActuatorCommand& a, const ActuatorCommand& b) {
  return same_action(a.action, b.action) && a.supervisor_state == b.supervisor_state && a.response_step == b.response_step &&
         a.frame_echo == b.frame_echo;
}
bool same_vehicle(const hal::VehicleStatus& a, const hal::VehicleStatus& b) {
  return same_bits(a.speed_mps, b.speed_mps) && same_bits(a.yaw_rate_radps, b.yaw_rate_radps) &&
         same_bits(a.steering_angle_rad, b.steering_angle_rad);
}
bool same_status(const ErmStatus& a, const ErmStatus& b) {
  return a.supervisor_state == b.supervisor_state && a.response_step == b.response_step && same_bits(a.error, b.error) &&
         same_bits(a.margin, b.margin) && a.detector_armed == b.detector_armed && a.faults == b.faults &&
         a.deadline_misses == b.deadline_misses;
}

// The verdict table of alive_counter.hpp, kept beside the real check.
struct CounterModel {
  std::uint8_t max_delta;
  bool synchronised = false;
  std::uint8_t last = 0;

  CounterVerdict check(std::uint8_t counter) {
    const auto c = static_cast<std::uint8_t>(counter & 0x0F);
    if (!synchronised) {
      synchronised = true;
      last = c;
      return CounterVerdict::initial;
    }
    const auto delta = static_cast<std::uint8_t>((c - last) & 0x0F);
    if (delta == 0) return CounterVerdict::repeated;
    last = c;
    if (delta == 1) return CounterVerdict::ok;
    return delta <= max_delta ? CounterVerdict::ok_some_lost : CounterVerdict::wrong_sequence;
  }
};

void decode_records(std::uint8_t mode, Bytes in) {
  const auto max_delta = static_cast<std::uint8_t>(mode >> 4);
  std::array<AliveCounterCheck, kIds.size()> checks{AliveCounterCheck(max_delta), AliveCounterCheck(max_delta),
                                                    AliveCounterCheck(max_delta), AliveCounterCheck(max_delta),
                                                    AliveCounterCheck(max_delta)};
  const auto clamped = std::clamp<std::uint8_t>(max_delta, 1, 15);
  ERM_FUZZ_CHECK(checks[0].max_delta() == clamped);
  std::array<CounterModel, kIds.size()> models{CounterModel{clamped}, CounterModel{clamped}, CounterModel{clamped},
                                               CounterModel{clamped}, CounterModel{clamped}};

  const PolicyCommand policy_sentinel{{-7.0, 9.0}};
  const TestTrigger trigger_sentinel{true};
  const ActuatorCommand actuator_sentinel{{-7.0, 9.0}, 77, 99, 0x5A};
  const hal::VehicleStatus vehicle_sentinel{-1.0, 1e9, -1e9};
  const ErmStatus status_sentinel{77, 99, -3.0, 1e30, true, 0xF0, 0xEE};

  while (!in.empty()) {
    const std::uint8_t flags = in.u8();
    hal::CanFrame frame;
    frame.extended_id = (flags & 1) != 0;
    frame.fd = (flags & 2) != 0;
    frame.bit_rate_switch = (flags & 4) != 0;
    frame.id = (flags & 16) != 0 ? in.u32() : kIds[in.u8() % kIds.size()];
    frame.length = in.u8();
    in.copy(frame.data.data(), (flags & 32) != 0 ? frame.data.size() : kMessageLength);
    if ((flags & 8) != 0) frame.data[kCrcByte] = reference_crc(frame.id, frame);
    if ((flags & 64) != 0) {
      for (auto& c : checks) c.reset();
      for (auto& m : models) m = CounterModel{clamped};
    }

    // An id that is none of ours is refused as such, whatever the frame.
    ERM_FUZZ_CHECK(check(frame, 0x7FF) == DecodeError::unknown_message);
    if (std::find(kIds.begin(), kIds.end(), frame.id) == kIds.end())
      ERM_FUZZ_CHECK(check(frame, frame.id) == DecodeError::unknown_message);

    std::array<bool, kIds.size()> accepted{};
    std::array<std::uint8_t, kIds.size()> counters{};
    accepted[0] = decode_one<PolicyCommand>(frame, kIds[0], policy_sentinel, same_policy, counters[0]);
    accepted[1] = decode_one<TestTrigger>(frame, kIds[1], trigger_sentinel, same_trigger, counters[1]);
    accepted[2] = decode_one<ActuatorCommand>(frame, kIds[2], actuator_sentinel, same_actuator, counters[2]);
    accepted[3] = decode_one<hal::VehicleStatus>(frame, kIds[3], vehicle_sentinel, same_vehicle, counters[3]);
    accepted[4] = decode_one<ErmStatus>(frame, kIds[4], status_sentinel, same_status, counters[4]);
    // A frame is at most one message: the id is part of the check.
    ERM_FUZZ_CHECK(std::count(accepted.begin(), accepted.end(), true) <= 1);
    for (std::size_t i = 0; i < kIds.size(); ++i) {
      if (!accepted[i]) continue;
      const CounterVerdict verdict = checks[i].check(counters[i]);
      ERM_FUZZ_CHECK(verdict == models[i].check(counters[i]));
      ERM_FUZZ_CHECK(std::strcmp(to_string(verdict), "unknown") != 0);
    }
  }
}

// ---- encode -----------------------------------------------------------------------------------

void check_action(const hal::Action& decoded, const hal::Action& sent) {
  const hal::Action s = hal::sanitize(sent);
  ERM_FUZZ_CHECK(decoded.a1 >= 0.0 && decoded.a1 <= 1.0 && decoded.a2 >= 0.0 && decoded.a2 <= 1.0);
  ERM_FUZZ_CHECK(within_half_step(decoded.a1, s.a1, 1.0 / 65535.0) && within_half_step(decoded.a2, s.a2, 1.0 / 65535.0));
}

// Rounded to `step`, clamped to [lo, hi]; NaN is sent as 0 (VehicleStatus).
void check_scaled(double decoded, double sent, double step, double lo, double hi) {
  const double expected = std::isnan(sent) ? 0.0 : std::clamp(sent, lo, hi);
  ERM_FUZZ_CHECK(decoded >= lo && decoded <= hi);
  ERM_FUZZ_CHECK(within_half_step(decoded, expected, step));
}

// ErmStatus's e_t and margin: a non-finite value is "none" (NaN); else rounded and clamped.
void check_optional(double decoded, double sent, double lo, double hi) {
  if (!std::isfinite(sent)) {
    ERM_FUZZ_CHECK(std::isnan(decoded));
    return;
  }
  ERM_FUZZ_CHECK(!std::isnan(decoded) && decoded >= lo && decoded <= hi);
  ERM_FUZZ_CHECK(within_half_step(decoded, std::clamp(sent, lo, hi), kErrorResolution));
}

template <class Message>
Message round_trip(const Message& m, std::uint32_t id, std::uint8_t counter) {
  const hal::CanFrame frame = encode(m, counter);
  check_encoded(frame, id, counter);
  Message out{};
  std::uint8_t c = 0xFF;
  ERM_FUZZ_CHECK(decode(frame, out, c) == base::Status::ok);
  ERM_FUZZ_CHECK(c == (counter & 0x0F));
  ERM_FUZZ_CHECK(same_frame(encode(out, c), frame));  // what was decoded encodes to the same frame
  return out;
}

void encode_records(Bytes in) {
  while (!in.empty()) {
    const std::size_t which = in.u8() % kIds.size();
    const std::uint8_t counter = in.u8();
    switch (which) {
      case 0: {
        PolicyCommand m;
        m.action = {in.f64(), in.f64()};
        check_action(round_trip(m, kPolicyCommandId, counter).action, m.action);
        break;
      }
      case 1: {
        TestTrigger m;
        m.manual_trigger = (in.u8() & 1) != 0;
        ERM_FUZZ_CHECK(round_trip(m, kTestTriggerId, counter).manual_trigger == m.manual_trigger);
        break;
      }
      case 2: {
        ActuatorCommand m;
        m.action = {in.f64(), in.f64()};
        m.supervisor_state = in.u8();
        m.response_step = in.u8();
        m.frame_echo = in.u8();
        const ActuatorCommand out = round_trip(m, kActuatorCommandId, counter);
        check_action(out.action, m.action);
        ERM_FUZZ_CHECK(out.supervisor_state == std::min(m.supervisor_state, kSupervisorFailsafe));
        ERM_FUZZ_CHECK(out.response_step == std::min(m.response_step, kMaxResponseStep));
        ERM_FUZZ_CHECK(out.frame_echo == m.frame_echo);
        break;
      }
      case 3: {
        hal::VehicleStatus m;
        m.speed_mps = in.f64();
        m.yaw_rate_radps = in.f64();
        m.steering_angle_rad = in.f64();
        const hal::VehicleStatus out = round_trip(m, kVehicleStatusId, counter);
        check_scaled(out.speed_mps, m.speed_mps, kSpeedResolution_mps, 0.0, 65535 * kSpeedResolution_mps);
        check_scaled(out.yaw_rate_radps, m.yaw_rate_radps, kAngleResolution_rad, -32768 * kAngleResolution_rad,
                     32767 * kAngleResolution_rad);
        check_scaled(out.steering_angle_rad, m.steering_angle_rad, kAngleResolution_rad, -32768 * kAngleResolution_rad,
                     32767 * kAngleResolution_rad);
        break;
      }
      default: {
        ErmStatus m;
        m.supervisor_state = in.u8();
        m.response_step = in.u8();
        m.error = in.f64();
        m.margin = in.f64();
        m.detector_armed = (in.u8() & 1) != 0;
        m.faults = in.u8();
        m.deadline_misses = in.u8();
        const ErmStatus out = round_trip(m, kErmStatusId, counter);
        ERM_FUZZ_CHECK(out.supervisor_state == std::min(m.supervisor_state, kSupervisorFailsafe));
        ERM_FUZZ_CHECK(out.response_step == std::min(m.response_step, kMaxResponseStep));
        check_optional(out.error, m.error, 0.0, (kErrorNotAvailable - 1) * kErrorResolution);
        check_optional(out.margin, m.margin, (kMarginNotAvailable + 1) * kErrorResolution, 32767 * kErrorResolution);
        ERM_FUZZ_CHECK(out.detector_armed == m.detector_armed);
        ERM_FUZZ_CHECK(out.faults == (m.faults & kFaultMask));
        ERM_FUZZ_CHECK(out.deadline_misses == (m.deadline_misses & 0x0F));
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const std::uint8_t mode = in.u8();
  if ((mode & 1) == 0) {
    decode_records(mode, in);
  } else {
    encode_records(in);
  }
  return 0;
}
