#pragma once
// The VAE's parameters in safetensors, under the PyTorch port's names and layouts
// (ctallec/world-models: encoder.conv1.weight [32, 3, 4, 4] ... decoder.deconv4.bias [3]), so
// a state_dict saved with the safetensors library loads here and ours loads there.
//
// A training checkpoint is the same file plus Adam's state: two more F32 tensors,
// "optimizer.adam.first_moment" and "optimizer.adam.second_moment" [4348547], in parameter
// block order, and metadata "optimizer.adam.steps" and "training.epochs_done".

#include <cstdint>
#include <string>
#include <vector>

#include "hal/base/expected.hpp"
#include "runtime/host/model_io/safetensors.hpp"

namespace erm::model_io {

struct VaeFile {
  std::vector<float> parameters;  // erm::vae::kParameterCount values, the port's order
  Metadata metadata;
};

struct VaeCheckpoint {
  VaeFile model;
  std::vector<float> first_moment, second_moment;
  std::uint64_t adam_steps = 0;
  int epochs_done = 0;
};

// Every one of the 22 tensors must be there, F32, with the port's shape; any other tensor is
// refused by name (the optimizer's two only with `allow_optimizer_state`).
base::Expected<VaeFile> read_vae(const std::string& path, bool allow_optimizer_state = false);
base::Expected<VaeCheckpoint> read_vae_checkpoint(const std::string& path);

base::Expected<std::uint64_t> write_vae(const std::string& path, const std::vector<float>& parameters,
                                        const Metadata& metadata);
base::Expected<std::uint64_t> write_vae_checkpoint(const std::string& path, const VaeCheckpoint& checkpoint);

}  // namespace erm::model_io
