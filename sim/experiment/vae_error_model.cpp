#include "sim/experiment/vae_error_model.hpp"

#include "algorithms/int8/int8_vae.hpp"
#include "algorithms/vae/float_vae.hpp"
#include "runtime/model_io/int8_file.hpp"
#include "runtime/model_io/vae_file.hpp"

namespace erm::sim {
namespace {

class Int8ErrorModel final : public ErrorModel {
 public:
  explicit Int8ErrorModel(const int8::Int8Model& model) : vae_(model) {}
  base::Result<double> error(const hal::Image& frame) noexcept override { return vae_.reconstruction_error(frame); }

 private:
  int8::Int8Vae vae_;
};

class FloatErrorModel final : public ErrorModel {
 public:
  explicit FloatErrorModel(std::vector<float> params) : vae_(std::move(params)) {}
  base::Result<double> error(const hal::Image& frame) noexcept override { return vae_.reconstruction_error(frame); }

 private:
  vae::FloatVae vae_;
};

}  // namespace

std::unique_ptr<ErrorModel> load_error_model(const std::string& path) {
  if (model_io::is_int8_model_path(path)) return std::make_unique<Int8ErrorModel>(model_io::read_int8_model(path).value());
  return std::make_unique<FloatErrorModel>(model_io::read_vae(path).value().parameters);
}

}  // namespace erm::sim
