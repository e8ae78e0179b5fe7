#pragma once
// The int8 model blob written to disk (erm-model quantize): checked as the loader would, then
// through a temporary file renamed into place (cli::AtomicOutput).

#include <cstdint>
#include <string>

#include "algorithms/int8/int8_model.hpp"
#include "hal/base/expected.hpp"

namespace erm::model_io {

// The bytes written, or why not.
base::Expected<std::uint64_t> write_int8_model(const std::string& path, const int8::Int8Model& model);

}  // namespace erm::model_io
