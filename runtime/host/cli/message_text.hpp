#pragma once
// The host tools' names for hal/base/message_text.hpp (text from input shown escaped and cut
// in one-line messages), which the firmware's start-up code uses too.

#include "hal/base/message_text.hpp"

namespace erm::cli {

using base::cut_quoted;
using base::echo;
using base::kMaxEchoChars;
using base::one_line;
using base::printable;
using base::quote;

}  // namespace erm::cli
