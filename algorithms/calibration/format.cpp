#include "algorithms/calibration/format.hpp"

#include <array>
#include <charconv>

namespace erm::calibration {

std::string format_number(double value) {
  std::array<char, 32> text{};  // the longest shortest-round-trip double is 24 characters
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

}  // namespace erm::calibration
