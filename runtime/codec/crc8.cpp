#include "runtime/codec/crc8.hpp"

#include <array>

namespace erm::codec {
namespace {

constexpr std::uint8_t kPolynomial = 0x1D;
constexpr std::uint8_t kXorValue = 0xFF;  // both the initial value and the final XOR

constexpr std::array<std::uint8_t, 256> make_table() noexcept {
  std::array<std::uint8_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned c = i;
    for (int k = 0; k < 8; ++k) c = (c & 0x80U) != 0 ? (c << 1) ^ kPolynomial : c << 1;
    table[i] = static_cast<std::uint8_t>(c & 0xFFU);
  }
  return table;
}

constexpr std::array<std::uint8_t, 256> kTable = make_table();

}  // namespace

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes, std::uint8_t previous_crc) noexcept {
  std::uint8_t c = static_cast<std::uint8_t>(previous_crc ^ kXorValue);
  for (const std::uint8_t b : bytes) c = kTable[static_cast<std::uint8_t>(c ^ b)];
  return static_cast<std::uint8_t>(c ^ kXorValue);
}

}  // namespace erm::codec
