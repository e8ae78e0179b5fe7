#pragma once
// The observation model the firmware runs, loaded from a model file: the int8 VAE (.ermq, the
// default) or the float VAE (.safetensors, selectable). Start-up code: it allocates the model
// once; its reconstruction_error is then heap-free.

#include <memory>
#include <string>

#include "runtime/executive/observation_model.hpp"

namespace erm::ecu {

// Loads `path`: .ermq -> int8, anything else -> float safetensors. Throws cli::InputError with
// the loader's one-line reason (file and field).
std::unique_ptr<executive::ObservationModel> load_observation_model(const std::string& path);

}  // namespace erm::ecu
