#pragma once
// The observation model of the host tools and the simulator: the int8 VAE (.ermq, as the
// firmware loads it) or the float VAE (.safetensors). Throws cli::InputError with the loader's
// one-line reason (file and field).

#include <memory>
#include <string>

#include "runtime/executive/observation_model.hpp"

namespace erm::model_io {

std::unique_ptr<executive::ObservationModel> load_observation_model(const std::string& path);

}  // namespace erm::model_io
