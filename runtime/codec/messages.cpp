#include "runtime/codec/messages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "hal/base/little_endian.hpp"
#include "runtime/codec/crc8.hpp"

namespace erm::codec {
namespace {

constexpr double kFractionScale = 65535.0;  // a in [0, 1] <-> u16 0..65535
constexpr std::uint8_t kCounterMask = 0x0F;

// The sanitised fraction rounded to the nearest u16 step, so the quantisation error is at most
// half a step (0.5 / 65535) and 0, 0.5-ish and 1 survive the trip as exactly as they can.
std::uint16_t quantize_fraction(double fraction) noexcept {
  return static_cast<std::uint16_t>(std::lround(fraction * kFractionScale));
}

double dequantize_fraction(std::uint16_t raw) noexcept { return static_cast<double>(raw) / kFractionScale; }

void put_u16(hal::CanFrame& frame, std::size_t offset, std::uint16_t value) noexcept {
  base::store_le(value, frame.data.data() + offset);  // Intel byte order: low byte first
}

std::uint16_t get_u16(const hal::CanFrame& frame, std::size_t offset) noexcept {
  return base::load_le<std::uint16_t>(frame.data.data() + offset);
}

void put_action(hal::CanFrame& frame, hal::Action action) noexcept {
  const hal::Action a = hal::sanitize(action);
  put_u16(frame, 0, quantize_fraction(a.a1));
  put_u16(frame, 2, quantize_fraction(a.a2));
}

// A physical value as its raw integer: rounded to the nearest step, clamped to [lo, hi] (in
// double first, so that an infinity is clamped too); NaN becomes 0.
long quantize(double value, double resolution, long lo, long hi) noexcept {
  if (std::isnan(value)) return 0;
  return std::lround(std::clamp(value / resolution, static_cast<double>(lo), static_cast<double>(hi)));
}

std::uint16_t as_u16_bits(long raw) noexcept { return static_cast<std::uint16_t>(static_cast<std::int16_t>(raw)); }

hal::Action get_action(const hal::CanFrame& frame) noexcept {
  return {dequantize_fraction(get_u16(frame, 0)), dequantize_fraction(get_u16(frame, 2))};
}

// The data ID in the CRC is the frame's own CAN ID: the receiver uses the ID it expects, so a
// frame copied onto another ID does not verify there.
std::uint8_t message_crc(std::uint32_t id, const hal::CanFrame& frame) noexcept {
  const std::array<std::uint8_t, 2> data_id{static_cast<std::uint8_t>(id & 0xFFU),
                                            static_cast<std::uint8_t>((id >> 8) & 0xFFU)};
  const std::uint8_t crc = crc8_sae_j1850(data_id);
  return crc8_sae_j1850(std::span<const std::uint8_t>(frame.data.data(), kCrcByte), crc);
}

hal::CanFrame empty_frame(std::uint32_t id) noexcept {
  hal::CanFrame frame;
  frame.id = id;
  frame.length = kMessageLength;
  return frame;
}

// Writes the alive counter and the CRC: the last step of every encoder.
// Byte 4 of ActuatorCommand and ErmStatus: state in bits 0..1, step in bits 2..6, each clamped
// into its domain (a state above failsafe is sent as failsafe, the cautious reading).
std::uint8_t state_and_step(std::uint8_t state, std::uint8_t step) noexcept {
  return static_cast<std::uint8_t>(std::min(state, kSupervisorFailsafe) | (std::min(step, kMaxResponseStep) << 2));
}

hal::CanFrame seal(hal::CanFrame frame, std::uint8_t alive_counter) noexcept {
  frame.data[kAliveCounterByte] = static_cast<std::uint8_t>(alive_counter & kCounterMask);
  frame.data[kCrcByte] = message_crc(frame.id, frame);
  return frame;
}

bool any_set(const hal::CanFrame& frame, std::size_t first, std::size_t last) noexcept {
  for (std::size_t i = first; i <= last; ++i) {
    if (frame.data[i] != 0) return true;
  }
  return false;
}

// The checks that depend on the message's signals (the frame format is already known good).
DecodeError check_payload(const hal::CanFrame& frame, std::uint32_t id) noexcept {
  switch (id) {
    case kPolicyCommandId:
      return any_set(frame, 4, 5) ? DecodeError::reserved_not_zero : DecodeError::none;
    case kTestTriggerId:
      return (frame.data[0] & 0xFEU) != 0 || any_set(frame, 1, 5) ? DecodeError::reserved_not_zero
                                                                  : DecodeError::none;
    case kActuatorCommandId:
      if ((frame.data[4] & 0x80U) != 0) return DecodeError::reserved_not_zero;
      [[fallthrough]];  // byte 4's state and step as ErmStatus's
    case kErmStatusId: {
      const std::uint8_t state = frame.data[4] & 0x03U;
      const std::uint8_t step = static_cast<std::uint8_t>((frame.data[4] >> 2) & 0x1FU);
      return state > kSupervisorFailsafe || step > kMaxResponseStep ? DecodeError::value_out_of_range : DecodeError::none;
    }
    case kVehicleStatusId: return DecodeError::none;  // every bit is a signal
    default:
      return DecodeError::unknown_message;
  }
}

}  // namespace

const char* to_string(DecodeError error) noexcept {
  switch (error) {
    case DecodeError::none: return "none";
    case DecodeError::unknown_message: return "unknown_message";
    case DecodeError::wrong_id: return "wrong_id";
    case DecodeError::extended_id: return "extended_id";
    case DecodeError::not_classic: return "not_classic";
    case DecodeError::wrong_length: return "wrong_length";
    case DecodeError::crc_mismatch: return "crc_mismatch";
    case DecodeError::counter_high_nibble: return "counter_high_nibble";
    case DecodeError::reserved_not_zero: return "reserved_not_zero";
    case DecodeError::value_out_of_range: return "value_out_of_range";
  }
  return "unknown";
}

DecodeError check(const hal::CanFrame& frame, std::uint32_t expected_id) noexcept {
  if (expected_id != kPolicyCommandId && expected_id != kTestTriggerId && expected_id != kActuatorCommandId &&
      expected_id != kVehicleStatusId && expected_id != kErmStatusId) {
    return DecodeError::unknown_message;
  }
  if (frame.id != expected_id) return DecodeError::wrong_id;
  if (frame.extended_id) return DecodeError::extended_id;
  if (frame.fd || frame.bit_rate_switch) return DecodeError::not_classic;
  if (frame.length != kMessageLength) return DecodeError::wrong_length;
  if (frame.data[kCrcByte] != message_crc(expected_id, frame)) return DecodeError::crc_mismatch;
  if ((frame.data[kAliveCounterByte] & ~kCounterMask) != 0) return DecodeError::counter_high_nibble;
  return check_payload(frame, expected_id);
}

hal::CanFrame encode(const PolicyCommand& message, std::uint8_t alive_counter) noexcept {
  hal::CanFrame frame = empty_frame(kPolicyCommandId);
  put_action(frame, message.action);
  return seal(frame, alive_counter);
}

hal::CanFrame encode(const TestTrigger& message, std::uint8_t alive_counter) noexcept {
  hal::CanFrame frame = empty_frame(kTestTriggerId);
  frame.data[0] = message.manual_trigger ? 0x01 : 0x00;
  return seal(frame, alive_counter);
}

hal::CanFrame encode(const ActuatorCommand& message, std::uint8_t alive_counter) noexcept {
  hal::CanFrame frame = empty_frame(kActuatorCommandId);
  put_action(frame, message.action);
  frame.data[4] = state_and_step(message.supervisor_state, message.response_step);
  frame.data[5] = message.frame_echo;
  return seal(frame, alive_counter);
}

hal::CanFrame encode(const hal::VehicleStatus& message, std::uint8_t alive_counter) noexcept {
  hal::CanFrame frame = empty_frame(kVehicleStatusId);
  put_u16(frame, 0, static_cast<std::uint16_t>(quantize(message.speed_mps, kSpeedResolution_mps, 0, 65535)));
  put_u16(frame, 2, as_u16_bits(quantize(message.yaw_rate_radps, kAngleResolution_rad, -32768, 32767)));
  put_u16(frame, 4, as_u16_bits(quantize(message.steering_angle_rad, kAngleResolution_rad, -32768, 32767)));
  return seal(frame, alive_counter);
}

hal::CanFrame encode(const ErmStatus& message, std::uint8_t alive_counter) noexcept {
  hal::CanFrame frame = empty_frame(kErmStatusId);
  const std::uint16_t error = std::isfinite(message.error)
                                  ? static_cast<std::uint16_t>(quantize(message.error, kErrorResolution, 0, kErrorNotAvailable - 1))
                                  : kErrorNotAvailable;
  const std::uint16_t margin = std::isfinite(message.margin)
                                   ? as_u16_bits(quantize(message.margin, kErrorResolution, kMarginNotAvailable + 1, 32767))
                                   : as_u16_bits(kMarginNotAvailable);
  put_u16(frame, 0, error);
  put_u16(frame, 2, margin);
  frame.data[4] = static_cast<std::uint8_t>(state_and_step(message.supervisor_state, message.response_step) |
                                            (message.detector_armed ? 0x80U : 0U));
  frame.data[5] = static_cast<std::uint8_t>((message.faults & kFaultMask) | ((message.deadline_misses & 0x0FU) << 4));
  return seal(frame, alive_counter);
}

base::Status decode(const hal::CanFrame& frame, PolicyCommand& out, std::uint8_t& alive_counter) noexcept {
  if (check(frame, kPolicyCommandId) != DecodeError::none) return base::Status::invalid_argument;
  out.action = get_action(frame);
  alive_counter = frame.data[kAliveCounterByte];
  return base::Status::ok;
}

base::Status decode(const hal::CanFrame& frame, TestTrigger& out, std::uint8_t& alive_counter) noexcept {
  if (check(frame, kTestTriggerId) != DecodeError::none) return base::Status::invalid_argument;
  out.manual_trigger = (frame.data[0] & 0x01U) != 0;
  alive_counter = frame.data[kAliveCounterByte];
  return base::Status::ok;
}

base::Status decode(const hal::CanFrame& frame, ActuatorCommand& out, std::uint8_t& alive_counter) noexcept {
  if (check(frame, kActuatorCommandId) != DecodeError::none) return base::Status::invalid_argument;
  out.action = get_action(frame);
  out.supervisor_state = frame.data[4] & 0x03U;
  out.response_step = static_cast<std::uint8_t>((frame.data[4] >> 2) & 0x1FU);
  out.frame_echo = frame.data[5];
  alive_counter = frame.data[kAliveCounterByte];
  return base::Status::ok;
}

base::Status decode(const hal::CanFrame& frame, hal::VehicleStatus& out, std::uint8_t& alive_counter) noexcept {
  if (check(frame, kVehicleStatusId) != DecodeError::none) return base::Status::invalid_argument;
  const auto as_signed = [&](std::size_t offset) { return static_cast<double>(static_cast<std::int16_t>(get_u16(frame, offset))); };
  out.speed_mps = static_cast<double>(get_u16(frame, 0)) * kSpeedResolution_mps;
  out.yaw_rate_radps = as_signed(2) * kAngleResolution_rad;
  out.steering_angle_rad = as_signed(4) * kAngleResolution_rad;
  alive_counter = frame.data[kAliveCounterByte];
  return base::Status::ok;
}

base::Status decode(const hal::CanFrame& frame, ErmStatus& out, std::uint8_t& alive_counter) noexcept {
  if (check(frame, kErmStatusId) != DecodeError::none) return base::Status::invalid_argument;
  const std::uint16_t error = get_u16(frame, 0);
  const auto margin = static_cast<std::int16_t>(get_u16(frame, 2));
  out.error = error == kErrorNotAvailable ? std::nan("") : error * kErrorResolution;
  out.margin = margin == kMarginNotAvailable ? std::nan("") : margin * kErrorResolution;
  out.supervisor_state = frame.data[4] & 0x03U;
  out.response_step = static_cast<std::uint8_t>((frame.data[4] >> 2) & 0x1FU);
  out.detector_armed = (frame.data[4] & 0x80U) != 0;
  out.faults = frame.data[5] & kFaultMask;
  out.deadline_misses = static_cast<std::uint8_t>(frame.data[5] >> 4);
  alive_counter = frame.data[kAliveCounterByte];
  return base::Status::ok;
}

}  // namespace erm::codec
