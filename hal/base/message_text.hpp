#pragma once
// Text from files and command lines inside one-line error messages. Such text may hold control
// bytes (a newline would split the message), invisible code points (a byte-order mark before
// a parameter name makes "unknown parameter 'detector.ule'" look like a bug in the tool), bytes
// that are not UTF-8, or a megabyte of anything. So it is shown escaped -- \n, \t, \xNN for
// control and stray bytes, \u{feff} for invisible code points -- and cut after 80 characters
// with "…". Visible UTF-8 (é, ✓) is shown as is.

#include <cstddef>
#include <string>
#include <string_view>

namespace erm::base {

inline constexpr std::size_t kMaxEchoChars = 80;

// The shortest text that reads back to `value` (std::to_chars): "0.1", "1e+30", "nan", "inf".
// How every number appears in messages, JSON and telemetry.
std::string format_number(double value);

// Escaped, not cut: for names that must be shown whole (tensor names, JSON paths).
std::string printable(std::string_view text);

// Escaped and cut after `max_chars` characters of `text`, with "…" when it was cut.
std::string echo(std::string_view text, std::size_t max_chars = kMaxEchoChars);

// "'" + echo(text) + "'": how a value read from input appears in a message.
std::string quote(std::string_view text);

// `message` with every '...'-quoted span longer than `max_chars` cut as echo() cuts: for
// messages built elsewhere that quote values uncut.
std::string cut_quoted(std::string_view message, std::size_t max_chars = kMaxEchoChars);

// A whole message made safe to print as one line: escaped, and cut to about `max_bytes` (at a
// character boundary, "…" in the cut). The last line of defence in run_tool, for messages
// built from text no caller cut.
std::string one_line(std::string_view message, std::size_t max_bytes = 480);

}  // namespace erm::base
