#pragma once
// A CAN frame as the ports exchange it: classic CAN (up to 8 data bytes) or CAN FD (up to 64),
// standard 11-bit or extended 29-bit identifier, with the receive time stamped by the driver.

#include <array>
#include <cstdint>

#include "hal/types/time.hpp"

namespace erm::hal {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFF'FFFF;
inline constexpr std::uint8_t kMaxClassicLength = 8;
inline constexpr std::uint8_t kMaxFdLength = 64;

struct CanFrame {
  std::uint32_t id = 0;
  bool extended_id = false;
  bool fd = false;               // CAN FD frame format
  bool bit_rate_switch = false;  // FD only: data phase at the higher bit rate
  std::uint8_t length = 0;       // data bytes; FD allows only 0..8, 12, 16, 20, 24, 32, 48, 64
  std::array<std::uint8_t, kMaxFdLength> data{};
  TimePoint receive_time{};  // set by the driver on reception; unused on send
};

// Data length code (0..15) <-> byte count, as in ISO 11898-1.
std::uint8_t length_from_dlc(std::uint8_t dlc) noexcept;     // 0xFF if dlc > 15
std::uint8_t dlc_from_length(std::uint8_t length) noexcept;  // smallest DLC holding `length`; 0xFF if > 64

// True if identifier, flags and length form a frame the bus can carry.
bool is_valid(const CanFrame& frame) noexcept;

}  // namespace erm::hal
