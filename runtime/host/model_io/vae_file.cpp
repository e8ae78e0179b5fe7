#include "runtime/host/model_io/vae_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "algorithms/vae/vae_architecture.hpp"
#include "runtime/host/model_io/printable.hpp"

namespace erm::model_io {
namespace {

constexpr const char* kFirstMoment = "optimizer.adam.first_moment";
constexpr const char* kSecondMoment = "optimizer.adam.second_moment";
constexpr const char* kAdamSteps = "optimizer.adam.steps";
constexpr const char* kEpochsDone = "training.epochs_done";

std::string tensor_name(const vae::TensorInfo& t) {
  return std::string(t.layer) + (t.is_bias ? ".bias" : ".weight");
}

Shape tensor_shape(const vae::TensorInfo& t) {
  Shape shape;
  for (int d = 0; d < t.rank; ++d) shape.push_back(static_cast<std::uint64_t>(t.shape[static_cast<std::size_t>(d)]));
  return shape;
}

bool is_vae_tensor(const std::string& name) {
  return std::any_of(vae::kTensors.begin(), vae::kTensors.end(),
                     [&](const vae::TensorInfo& t) { return tensor_name(t) == name; });
}

// A NaN or Inf weight makes the model compute NaN, or something silently wrong where a ReLU
// swallows the NaN, and the firmware would run it; refused at load, as the int8 loader refuses
// a non-finite scale. "" if all finite.
std::string non_finite_problem(const SafetensorsFile& file, std::string_view name, const std::vector<float>& values) {
  const auto bad = std::find_if(values.begin(), values.end(), [](float v) { return !std::isfinite(v); });
  if (bad == values.end()) return "";
  return file.source + ": " + tensor_label(name) + ": element " + std::to_string(bad - values.begin()) + " is " +
         (std::isnan(*bad) ? "NaN" : *bad > 0 ? "+Inf"
                                              : "-Inf") +
         " (a model with non-finite weights is refused)";
}

base::Expected<VaeFile> decode_vae(const SafetensorsFile& file, bool allow_optimizer_state) {
  for (const auto& t : file.tensors) {
    const bool optimizer = t.name == kFirstMoment || t.name == kSecondMoment;
    if (!is_vae_tensor(t.name) && !(optimizer && allow_optimizer_state))
      return base::Expected<VaeFile>::failure(file.source + ": " + tensor_label(t.name) +
                                              ": not a parameter of the World Models VAE (encoder.conv1 ... decoder.deconv4)");
  }
  VaeFile out;
  out.metadata = file.metadata;
  out.parameters.resize(vae::kParameterCount);
  for (const auto& t : vae::kTensors) {
    auto values = f32_tensor(file, tensor_name(t), tensor_shape(t));
    if (!values.ok()) return base::Expected<VaeFile>::failure(values.error());
    if (auto problem = non_finite_problem(file, tensor_name(t), values.value()); !problem.empty())
      return base::Expected<VaeFile>::failure(problem);
    std::copy(values.value().begin(), values.value().end(), out.parameters.begin() + static_cast<std::ptrdiff_t>(t.offset));
  }
  return base::Expected<VaeFile>::success(std::move(out));
}

template <class T>
base::Expected<T> metadata_number(const SafetensorsFile& file, const char* key) {
  const auto it = file.metadata.find(key);
  if (it == file.metadata.end()) return base::Expected<T>::failure(file.source + ": __metadata__." + key + ": missing");
  T value{};
  const auto [end, error] = std::from_chars(it->second.data(), it->second.data() + it->second.size(), value);
  if (error != std::errc{} || end != it->second.data() + it->second.size())
    return base::Expected<T>::failure(file.source + ": __metadata__." + key + ": " + cli::quote(it->second) + " is not a whole number");
  return base::Expected<T>::success(value);
}

}  // namespace

base::Expected<VaeFile> read_vae(const std::string& path, bool allow_optimizer_state) {
  auto file = read_safetensors(path);
  if (!file.ok()) return base::Expected<VaeFile>::failure(file.error());
  return decode_vae(file.value(), allow_optimizer_state);
}

base::Expected<VaeCheckpoint> read_vae_checkpoint(const std::string& path) {
  using Result = base::Expected<VaeCheckpoint>;
  auto file = read_safetensors(path);
  if (!file.ok()) return Result::failure(file.error());
  auto model = decode_vae(file.value(), true);
  if (!model.ok()) return Result::failure(model.error());
  VaeCheckpoint out;
  out.model = std::move(model).take();
  const Shape block{vae::kParameterCount};
  auto m = f32_tensor(file.value(), kFirstMoment, block);
  if (!m.ok()) return Result::failure(m.error());
  auto v = f32_tensor(file.value(), kSecondMoment, block);
  if (!v.ok()) return Result::failure(v.error());
  for (const auto& [name, moment] : {std::pair{kFirstMoment, &m}, std::pair{kSecondMoment, &v}})
    if (auto problem = non_finite_problem(file.value(), name, moment->value()); !problem.empty()) return Result::failure(problem);
  auto steps = metadata_number<std::uint64_t>(file.value(), kAdamSteps);
  if (!steps.ok()) return Result::failure(steps.error());
  auto epochs = metadata_number<int>(file.value(), kEpochsDone);
  if (!epochs.ok()) return Result::failure(epochs.error());
  out.first_moment = std::move(m).value();
  out.second_moment = std::move(v).value();
  out.adam_steps = steps.value();
  out.epochs_done = epochs.value();
  out.model.metadata.erase(kAdamSteps);
  out.model.metadata.erase(kEpochsDone);
  return Result::success(std::move(out));
}

namespace {

struct Encoded {
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<TensorView> views;
};

Encoded encode_vae(const std::vector<float>& parameters) {
  Encoded e;
  e.bytes.reserve(vae::kTensors.size() + 2);
  for (const auto& t : vae::kTensors) {
    e.bytes.push_back(f32_bytes(std::span<const float>(parameters).subspan(t.offset, t.count)));
    e.views.push_back({tensor_name(t), Dtype::f32, tensor_shape(t), e.bytes.back()});
  }
  return e;
}

}  // namespace

base::Expected<std::uint64_t> write_vae(const std::string& path, const std::vector<float>& parameters, const Metadata& metadata) {
  if (parameters.size() != vae::kParameterCount)
    return base::Expected<std::uint64_t>::failure(path + ": " + std::to_string(parameters.size()) + " parameters, the VAE has " +
                                                  std::to_string(vae::kParameterCount));
  const Encoded e = encode_vae(parameters);
  return write_safetensors(path, e.views, metadata);
}

base::Expected<std::uint64_t> write_vae_checkpoint(const std::string& path, const VaeCheckpoint& checkpoint) {
  if (checkpoint.model.parameters.size() != vae::kParameterCount ||
      checkpoint.first_moment.size() != vae::kParameterCount || checkpoint.second_moment.size() != vae::kParameterCount)
    return base::Expected<std::uint64_t>::failure(path + ": checkpoint arrays are not " + std::to_string(vae::kParameterCount) +
                                                  " values each");
  Encoded e = encode_vae(checkpoint.model.parameters);
  const Shape block{vae::kParameterCount};
  e.bytes.push_back(f32_bytes(checkpoint.first_moment));
  e.views.push_back({kFirstMoment, Dtype::f32, block, e.bytes.back()});
  e.bytes.push_back(f32_bytes(checkpoint.second_moment));
  e.views.push_back({kSecondMoment, Dtype::f32, block, e.bytes.back()});
  Metadata metadata = checkpoint.model.metadata;
  metadata[kAdamSteps] = std::to_string(checkpoint.adam_steps);
  metadata[kEpochsDone] = std::to_string(checkpoint.epochs_done);
  return write_safetensors(path, e.views, metadata);
}

}  // namespace erm::model_io
