#pragma once
// CRC-8 SAE J1850, the checksum of our CAN messages: polynomial 0x1D, initial value 0xFF, final
// XOR 0xFF, not reflected — AUTOSAR's Crc_CalculateCRC8. crc8_sae_j1850("123456789") == 0x4B.
//
// Incremental like base::crc32_update: pass the result over the preceding bytes as
// `previous_crc` (0x00 for none, which is where the initial 0xFF comes from), so
//   crc8_sae_j1850(b, crc8_sae_j1850(a)) == crc8_sae_j1850(a followed by b).
// That is AUTOSAR's Crc_CalculateCRC8 with IsFirstCall = FALSE and Crc_StartValue8 = the
// previous result; the first call (previous_crc = 0x00) matches IsFirstCall = TRUE.

#include <cstdint>
#include <span>

namespace erm::codec {

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes, std::uint8_t previous_crc = 0x00) noexcept;

}  // namespace erm::codec
