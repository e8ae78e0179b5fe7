#include "hal/types/can_frame.hpp"

namespace erm::hal {
namespace {

constexpr std::array<std::uint8_t, 16> kDlcToLength{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

}  // namespace

std::uint8_t length_from_dlc(std::uint8_t dlc) noexcept {
  return dlc < kDlcToLength.size() ? kDlcToLength[dlc] : std::uint8_t{0xFF};
}

std::uint8_t dlc_from_length(std::uint8_t length) noexcept {
  for (std::uint8_t dlc = 0; dlc < kDlcToLength.size(); ++dlc) {
    if (kDlcToLength[dlc] >= length) return dlc;
  }
  return 0xFF;
}

bool is_valid(const CanFrame& frame) noexcept {
  if (frame.id > (frame.extended_id ? kMaxExtendedId : kMaxStandardId)) return false;
  if (!frame.fd) return frame.length <= kMaxClassicLength && !frame.bit_rate_switch;
  const std::uint8_t dlc = dlc_from_length(frame.length);
  return dlc != 0xFF && length_from_dlc(dlc) == frame.length;
}

}  // namespace erm::hal
