#pragma once
// Numbers in error messages: the shortest text that reads back as the same double.

#include <string>

namespace erm::calibration {

std::string format_number(double value);

}  // namespace erm::calibration
