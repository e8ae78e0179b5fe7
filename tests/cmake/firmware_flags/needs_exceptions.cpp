// A tick-path file that needs exceptions: compiled with the firmware image's flags, it must fail.
#include <stdexcept>

int parse_or_throw(int value) {
  if (value < 0) throw std::invalid_argument("negative");
  return value;
}

int parse(int value) {
  try {
    return parse_or_throw(value);
  } catch (const std::exception&) {
    return 0;
  }
}
