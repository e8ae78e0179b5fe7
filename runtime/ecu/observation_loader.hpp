#pragma once
// The observation model the firmware runs: the int8 VAE from its .ermq blob. Start-up code: it
// allocates the model once; its reconstruction_error is then heap-free. (The float VAE is a
// host-side choice: runtime/host/model_io/observation_loader.hpp.)

#include <memory>
#include <string>

#include "hal/base/expected.hpp"
#include "runtime/executive/observation_model.hpp"

namespace erm::ecu {

// The model, or the loader's one-line reason (file and field).
base::Expected<std::unique_ptr<executive::ObservationModel>> load_int8_observation_model(const std::string& path);

}  // namespace erm::ecu
