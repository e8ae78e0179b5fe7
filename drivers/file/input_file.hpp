#pragma once
// Input files, checked before they are read (start-up code of the firmware and of the host
// tools): a regular file no larger than the caller's cap, or a FIFO (a shell pipe, <(...)),
// whose reading stops at the cap. A directory, a device such as /dev/zero, or a socket is
// refused by name, so nothing reads an endless input until memory runs out or takes a
// directory for an empty file. Errors are values, one line naming the file:
// "cfg: is a directory", "/dev/zero: not a regular file",
// "big.json: 20000000 bytes, over the limit of 16777216 for a JSON file".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "hal/base/expected.hpp"

namespace erm::drivers {

struct InputFile {
  bool regular = true;     // false: a FIFO, its size unknown until read
  std::uint64_t size = 0;  // bytes, for a regular file
};

// The problem with `path` as an input of at most `max_bytes` ("PATH: problem"), or nullopt;
// `kind` names the cap in the message ("a JSON file"). Fills `info` when there is none.
std::optional<std::string> input_file_problem(const std::string& path, std::uint64_t max_bytes,
                                              const char* kind = "an input file", InputFile* info = nullptr);

// The whole file, at most `max_bytes` (a FIFO is refused when it reaches the cap).
base::Expected<std::string> read_input_file(const std::string& path, std::uint64_t max_bytes,
                                            const char* kind = "an input file");

// A leading UTF-8 byte-order mark, which some editors write, removed (the text otherwise kept).
std::string_view without_bom(std::string_view text);

}  // namespace erm::drivers
