#pragma once
// Little-endian integers and floats, assembled byte by byte: the result is the same whatever
// the host's byte order, so no std::endian branch is needed (and GCC turns these loops into a
// plain load or store on a little-endian target).

#include <bit>
#include <cstddef>
#include <cstdint>

namespace erm::base {

template <class U>
constexpr U load_le(const std::uint8_t* bytes) noexcept {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | static_cast<U>(static_cast<U>(bytes[i]) << (8 * i)));
  return v;
}

template <class U>
constexpr void store_le(U v, std::uint8_t* bytes) noexcept {
  for (std::size_t i = 0; i < sizeof(U); ++i) bytes[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline float load_f32_le(const std::uint8_t* bytes) noexcept {
  return std::bit_cast<float>(load_le<std::uint32_t>(bytes));
}

inline void store_f32_le(float v, std::uint8_t* bytes) noexcept {
  store_le(std::bit_cast<std::uint32_t>(v), bytes);
}

}  // namespace erm::base
