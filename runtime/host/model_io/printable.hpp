#pragma once
// Tensor names and metadata keys are arbitrary UTF-8 and may hold control characters; errors
// must stay one line, so names are shown escaped (runtime/host/cli/message_text.hpp: \n, \t, \xNN,
// invisible code points as \u{...}). Visible UTF-8 above ASCII is shown as is.

#include <string>
#include <string_view>

#include "runtime/host/cli/message_text.hpp"

namespace erm::model_io {

using cli::printable;

// "tensor 'encoder.conv1.weight'", for messages.
inline std::string tensor_label(std::string_view name) { return "tensor '" + printable(name) + "'"; }

}  // namespace erm::model_io
