#include "hal/base/message_text.hpp"

#include <array>
#include <charconv>
#include <cstdint>

namespace erm::base {
namespace {

constexpr char kHex[] = "0123456789abcdef";

// The well-formed UTF-8 sequence at the start of `text` (no overlongs, surrogates or code
// points above U+10FFFF): its length and code point, or length 0.
struct Decoded {
  std::size_t length = 0;
  std::uint32_t code = 0;
};

Decoded decode(std::string_view text) {
  const auto byte = [&](std::size_t i) { return i < text.size() ? static_cast<unsigned char>(text[i]) : 0u; };
  const unsigned b0 = byte(0);
  if (b0 < 0x80) return {1, b0};
  std::size_t length = 0;
  std::uint32_t code = 0;
  unsigned low = 0x80, high = 0xBF;  // the second byte's range
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    length = 2;
    code = b0 & 0x1F;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    length = 3;
    code = b0 & 0x0F;
    if (b0 == 0xE0) low = 0xA0;
    if (b0 == 0xED) high = 0x9F;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    length = 4;
    code = b0 & 0x07;
    if (b0 == 0xF0) low = 0x90;
    if (b0 == 0xF4) high = 0x8F;
  } else {
    return {};
  }
  if (byte(1) < low || byte(1) > high) return {};
  for (std::size_t i = 1; i < length; ++i) {
    if (byte(i) < 0x80 || byte(i) > 0xBF) return {};
    code = (code << 6) | (byte(i) & 0x3F);
  }
  return {length, code};
}

// Code points that print as nothing or rearrange the text around them: C1 controls, the soft
// hyphen, zero-width and direction marks, line and paragraph separators, the byte-order mark.
bool invisible(std::uint32_t c) {
  return (c >= 0x80 && c <= 0x9F) || c == 0xAD || c == 0x061C || c == 0x180E || (c >= 0x200B && c <= 0x200F) ||
         (c >= 0x2028 && c <= 0x202E) || (c >= 0x2060 && c <= 0x206F) || c == 0xFEFF || (c >= 0xFFF9 && c <= 0xFFFB);
}

void append_byte_escape(std::string& out, unsigned char c) {
  out += "\\x";
  out += kHex[c >> 4];
  out += kHex[c & 0xF];
}

void append_code_escape(std::string& out, std::uint32_t c) {
  out += "\\u{";
  std::string digits;
  do {
    digits.insert(digits.begin(), kHex[c & 0xF]);
    c >>= 4;
  } while (c != 0);
  out += digits + "}";
}

// Appends one character of `text` (at `at`), escaped as needed; returns the bytes it took.
std::size_t append_character(std::string& out, std::string_view text, std::size_t at) {
  const Decoded d = decode(text.substr(at));
  const auto first = static_cast<unsigned char>(text[at]);
  if (d.length == 0) {
    append_byte_escape(out, first);
    return 1;
  }
  if (d.length == 1) {
    if (first == '\n') out += "\\n";
    else if (first == '\t') out += "\\t";
    else if (first == '\r') out += "\\r";
    else if (first < 0x20 || first == 0x7F) append_byte_escape(out, first);
    else out += static_cast<char>(first);
    return 1;
  }
  if (invisible(d.code)) append_code_escape(out, d.code);
  else out.append(text.substr(at, d.length));
  return d.length;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t at = 0; at < text.size();) at += append_character(out, text, at);
  return out;
}

std::string echo(std::string_view text, std::size_t max_chars) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t chars = 0; at < text.size() && chars < max_chars; ++chars) at += append_character(out, text, at);
  if (at < text.size()) out += "…";
  return out;
}

std::string quote(std::string_view text) { return "'" + echo(text) + "'"; }

std::string cut_quoted(std::string_view message, std::size_t max_chars) {
  std::string out;
  std::size_t at = 0;
  while (at < message.size()) {
    const auto open = message.find('\'', at);
    const auto close = open == std::string_view::npos ? open : message.find('\'', open + 1);
    if (close == std::string_view::npos) break;
    out.append(message.substr(at, open + 1 - at));
    out += echo(message.substr(open + 1, close - open - 1), max_chars);
    out += '\'';
    at = close + 1;
  }
  if (at < message.size()) out.append(message.substr(at));
  return out;
}

std::string one_line(std::string_view message, std::size_t max_bytes) {
  std::string out = printable(message);
  if (out.size() <= max_bytes) return out;
  std::size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;  // not inside a character
  out.resize(cut);
  return out + "…";
}

std::string format_number(double value) {
  std::array<char, 32> text{};  // the longest shortest-round-trip double is 24 characters
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

}  // namespace erm::base
