#pragma once
// Tensor names and metadata keys are arbitrary UTF-8 and may hold control characters; errors
// must stay one line, so names are shown with those escaped (\n, \t, \xNN). UTF-8 above ASCII
// is shown as is.

#include <string>
#include <string_view>

namespace erm::model_io {

inline std::string printable(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c == 0x7F) {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    } else {
      out += ch;
    }
  }
  return out;
}

// "tensor 'encoder.conv1.weight'", for messages.
inline std::string tensor_label(std::string_view name) { return "tensor '" + printable(name) + "'"; }

}  // namespace erm::model_io
