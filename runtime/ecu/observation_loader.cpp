#include "runtime/ecu/observation_loader.hpp"

#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "runtime/model_io/int8_file.hpp"
#include "runtime/model_io/vae_file.hpp"

namespace erm::ecu {
namespace {

// A VAE and its observation adapter, owned together.
template <class Vae>
class OwnedObservation final : public executive::ObservationModel {
 public:
  template <class Arg>
  explicit OwnedObservation(Arg&& arg) : vae_(std::forward<Arg>(arg)), adapter_(vae_) {}
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept override {
    return adapter_.reconstruction_error(frame);
  }

 private:
  Vae vae_;
  executive::VaeObservation<Vae> adapter_;
};

}  // namespace

std::unique_ptr<executive::ObservationModel> load_observation_model(const std::string& path) {
  if (model_io::is_int8_model_path(path))
    return std::make_unique<OwnedObservation<int8::Int8Vae>>(model_io::read_int8_model(path).value());
  return std::make_unique<OwnedObservation<vae::FloatVae>>(model_io::read_vae(path).value().parameters);
}

}  // namespace erm::ecu
