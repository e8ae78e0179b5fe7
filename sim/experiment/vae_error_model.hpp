#pragma once
// The two VAEs behind the experiments' ErrorModel: the int8 model the firmware runs (the
// default) or the float one.

#include <memory>
#include <string>

#include "sim/experiment/closed_loop.hpp"

namespace erm::sim {

// Loads `path`: .ermq -> int8, anything else -> float safetensors. Throws cli::InputError with
// the loader's one-line reason.
std::unique_ptr<ErrorModel> load_error_model(const std::string& path);

}  // namespace erm::sim
