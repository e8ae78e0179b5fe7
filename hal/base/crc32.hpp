#pragma once
// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF), the
// checksum of our file formats (datasets, model blobs). Incremental: crc = crc32_update(crc, ...)
// starting from 0; crc32_update(0, "123456789") == 0xCBF43926.

#include <cstddef>
#include <cstdint>
#include <span>

namespace erm::base {

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) noexcept;

}  // namespace erm::base
