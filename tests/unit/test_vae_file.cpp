// The VAE in safetensors: the port's names, shapes and order; round trips of models and
// checkpoints; a file PyTorch would write (tensors built here, not by our writer's VAE code)
// loads; a wrong shape, a missing or foreign tensor, or a truncated file is refused by name.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "algorithms/vae/parameters.hpp"
#include "algorithms/vae/vae_architecture.hpp"
#include "runtime/host/model_io/vae_file.hpp"

using namespace erm;

namespace {

std::string temp_path(const char* name) { return std::string("/tmp/erm_test_vae_file_") + name; }

std::vector<float> parameters() {
  std::vector<float> p(vae::kParameterCount);
  vae::initialise_parameters(p, 42);
  return p;
}

// The state_dict of ctallec/world-models' VAE as PyTorch lists it, written out by hand.
struct PortTensor {
  const char* name;
  model_io::Shape shape;
};
const PortTensor kPortStateDict[] = {
    {"encoder.conv1.weight", {32, 3, 4, 4}},
    {"encoder.conv1.bias", {32}},
    {"encoder.conv2.weight", {64, 32, 4, 4}},
    {"encoder.conv2.bias", {64}},
    {"encoder.conv3.weight", {128, 64, 4, 4}},
    {"encoder.conv3.bias", {128}},
    {"encoder.conv4.weight", {256, 128, 4, 4}},
    {"encoder.conv4.bias", {256}},
    {"encoder.fc_mu.weight", {32, 1024}},
    {"encoder.fc_mu.bias", {32}},
    {"encoder.fc_logsigma.weight", {32, 1024}},
    {"encoder.fc_logsigma.bias", {32}},
    {"decoder.fc1.weight", {1024, 32}},
    {"decoder.fc1.bias", {1024}},
    {"decoder.deconv1.weight", {1024, 128, 5, 5}},
    {"decoder.deconv1.bias", {128}},
    {"decoder.deconv2.weight", {128, 64, 5, 5}},
    {"decoder.deconv2.bias", {64}},
    {"decoder.deconv3.weight", {64, 32, 6, 6}},
    {"decoder.deconv3.bias", {32}},
    {"decoder.deconv4.weight", {32, 3, 6, 6}},
    {"decoder.deconv4.bias", {3}},
};

std::size_t elements(const model_io::Shape& s) {
  std::size_t n = 1;
  for (auto d : s) n *= static_cast<std::size_t>(d);
  return n;
}

// Writes the port's tensors with value = a function of (tensor index, element), through the
// generic safetensors writer only; `change` may alter one entry's shape or name first.
std::string write_port_file(const char* file, std::size_t skip = SIZE_MAX, const char* rename = nullptr,
                            model_io::Shape reshape = {}) {
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<model_io::TensorView> views;
  bytes.reserve(std::size(kPortStateDict));
  for (std::size_t t = 0; t < std::size(kPortStateDict); ++t) {
    if (t == skip && rename == nullptr && reshape.empty()) continue;
    model_io::Shape shape = (t == skip && !reshape.empty()) ? reshape : kPortStateDict[t].shape;
    std::vector<float> values(elements(shape));
    for (std::size_t k = 0; k < values.size(); ++k) values[k] = static_cast<float>(t) + 1e-6f * static_cast<float>(k % 1000);
    bytes.push_back(model_io::f32_bytes(values));
    views.push_back({(t == skip && rename) ? rename : kPortStateDict[t].name, model_io::Dtype::f32, shape, bytes.back()});
  }
  const std::string path = temp_path(file);
  REQUIRE(model_io::write_safetensors(path, views, {{"format", "pt"}}).ok());
  return path;
}

}  // namespace

TEST_CASE("a state_dict laid out as PyTorch's loads into the parameter block", "[vae][model_io]") {
  const auto loaded = model_io::read_vae(write_port_file("port.safetensors"));
  REQUIRE(loaded.ok());
  const auto& p = loaded.value().parameters;
  REQUIRE(p.size() == vae::kParameterCount);
  // Each tensor of the port lands at its place in the block, element order kept.
  for (std::size_t t = 0; t < vae::kTensors.size(); ++t) {
    const auto& info = vae::kTensors[t];
    INFO(info.layer);
    CHECK(p[info.offset] == static_cast<float>(t));
    CHECK(p[info.offset + info.count - 1] == static_cast<float>(t) + 1e-6f * static_cast<float>((info.count - 1) % 1000));
    CHECK(info.count == elements(kPortStateDict[t].shape));
  }
  CHECK(loaded.value().metadata.at("format") == "pt");
}

TEST_CASE("models and checkpoints round-trip", "[vae][model_io]") {
  const auto p = parameters();
  const std::string path = temp_path("model.safetensors");
  REQUIRE(model_io::write_vae(path, p, {{"erm.epochs", "3"}}).ok());
  const auto back = model_io::read_vae(path).value();
  CHECK(back.parameters == p);
  CHECK(back.metadata.at("erm.epochs") == "3");

  model_io::VaeCheckpoint ckpt;
  ckpt.model.parameters = p;
  ckpt.first_moment.assign(vae::kParameterCount, 0.25f);
  ckpt.second_moment.assign(vae::kParameterCount, 0.5f);
  ckpt.adam_steps = 1234;
  ckpt.epochs_done = 7;
  const std::string ckpt_path = temp_path("ckpt.safetensors");
  REQUIRE(model_io::write_vae_checkpoint(ckpt_path, ckpt).ok());
  const auto again = model_io::read_vae_checkpoint(ckpt_path).value();
  CHECK(again.model.parameters == p);
  CHECK(again.first_moment == ckpt.first_moment);
  CHECK(again.second_moment == ckpt.second_moment);
  CHECK(again.adam_steps == 1234);
  CHECK(again.epochs_done == 7);
  // A checkpoint is not a model: its optimizer tensors are foreign to read_vae ...
  const auto as_model = model_io::read_vae(ckpt_path);
  REQUIRE_FALSE(as_model.ok());
  CHECK_THAT(as_model.error(), Catch::Contains("optimizer.adam.first_moment") && Catch::Contains("not a parameter"));
  // ... unless asked for, and a model is not a checkpoint.
  CHECK(model_io::read_vae(ckpt_path, true).ok());
  const auto as_ckpt = model_io::read_vae_checkpoint(path);
  REQUIRE_FALSE(as_ckpt.ok());
  CHECK_THAT(as_ckpt.error(), Catch::Contains("optimizer.adam.first_moment"));
}

TEST_CASE("wrong, missing and foreign tensors are refused by name", "[vae][model_io]") {
  const auto wrong_shape = model_io::read_vae(write_port_file("shape.safetensors", 2, nullptr, {64, 32, 5, 5}));
  REQUIRE_FALSE(wrong_shape.ok());
  CHECK_THAT(wrong_shape.error(), Catch::Contains("encoder.conv2.weight") && Catch::Contains("[64, 32, 4, 4]") &&
                                      Catch::Contains("[64, 32, 5, 5]"));
  const auto missing = model_io::read_vae(write_port_file("missing.safetensors", 21));
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error(), Catch::Contains("decoder.deconv4.bias"));
  const auto foreign = model_io::read_vae(write_port_file("foreign.safetensors", 9, "encoder.fc_mean.bias"));
  REQUIRE_FALSE(foreign.ok());
  CHECK_THAT(foreign.error(), Catch::Contains("encoder.fc_mean.bias") && Catch::Contains("not a parameter"));
  CHECK(model_io::write_vae(temp_path("short.safetensors"), std::vector<float>(10), {}).ok() == false);
}

TEST_CASE("a truncated model file is refused, never half-loaded", "[vae][model_io]") {
  const std::string path = temp_path("whole.safetensors");
  REQUIRE(model_io::write_vae(path, parameters(), {}).ok());
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::size_t keep : {std::size_t{0}, std::size_t{7}, std::size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string cut = temp_path("cut.safetensors");
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    const auto result = model_io::read_vae(cut);
    INFO("kept " << keep << " of " << bytes.size() << " bytes");
    CHECK_FALSE(result.ok());
    CHECK_THAT(result.error(), Catch::Contains("cut.safetensors"));
  }
}

TEST_CASE("a model with a NaN or Inf weight is refused at load, naming the file and tensor", "[vae][model_io]") {
  // Such a model computes NaN, or something silently wrong where a ReLU swallows the NaN (a NaN
  // in encoder.conv1 gave a finite e_t); the firmware would run it.
  const vae::TensorInfo& t = vae::kTensors[2];  // encoder.conv2.weight
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    auto p = parameters();
    p[t.offset + 5] = bad;
    const std::string path = temp_path("nan.safetensors");
    REQUIRE(model_io::write_vae(path, p, {}).ok());
    const auto loaded = model_io::read_vae(path);
    REQUIRE_FALSE(loaded.ok());
    CHECK(loaded.error() == path + ": tensor 'encoder.conv2.weight': element 5 is " + (std::isnan(bad) ? "NaN" : "+Inf") +
                                " (a model with non-finite weights is refused)");
    std::remove(path.c_str());
  }
  // A checkpoint's Adam state too: resuming from it would spread the NaN into every weight.
  model_io::VaeCheckpoint ckpt;
  ckpt.model.parameters = parameters();
  ckpt.first_moment.assign(vae::kParameterCount, 0.0f);
  ckpt.second_moment.assign(vae::kParameterCount, 0.0f);
  ckpt.second_moment[17] = -std::numeric_limits<float>::infinity();
  const std::string path = temp_path("nan.ckpt.safetensors");
  REQUIRE(model_io::write_vae_checkpoint(path, ckpt).ok());
  CHECK_THAT(model_io::read_vae_checkpoint(path).error(),
             Catch::Equals(path + ": tensor 'optimizer.adam.second_moment': element 17 is -Inf (a model with non-finite weights is refused)"));
  std::remove(path.c_str());
}
