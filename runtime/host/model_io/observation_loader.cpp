#include "runtime/host/model_io/observation_loader.hpp"

#include "algorithms/vae/float_vae.hpp"
#include "runtime/ecu/observation_loader.hpp"
#include "runtime/host/cli/tool_main.hpp"
#include "runtime/host/model_io/vae_file.hpp"
#include "runtime/model_io/int8_file.hpp"

namespace erm::model_io {

std::unique_ptr<executive::ObservationModel> load_observation_model(const std::string& path) {
  if (is_int8_model_path(path)) return cli::value_or_throw(ecu::load_int8_observation_model(path));
  auto file = cli::value_or_throw(read_vae(path));
  return std::make_unique<executive::OwnedVaeObservation<vae::FloatVae>>(std::move(file.parameters));
}

}  // namespace erm::model_io
