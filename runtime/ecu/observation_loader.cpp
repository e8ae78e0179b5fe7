#include "runtime/ecu/observation_loader.hpp"

#include "algorithms/int8/int8_vae.hpp"
#include "runtime/model_io/int8_file.hpp"

namespace erm::ecu {

base::Expected<std::unique_ptr<executive::ObservationModel>> load_int8_observation_model(const std::string& path) {
  using Result = base::Expected<std::unique_ptr<executive::ObservationModel>>;
  if (!model_io::is_int8_model_path(path))
    return Result::failure(path + ": the firmware runs the int8 VAE (.ermq); the float VAE runs in erm-sim ecu");
  auto model = model_io::read_int8_model(path);
  if (!model.ok()) return Result::failure(model.error());
  return Result::success(std::make_unique<executive::OwnedVaeObservation<int8::Int8Vae>>(model.value()));
}

}  // namespace erm::ecu
