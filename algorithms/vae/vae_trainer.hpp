#pragma once
// Training of the VAE: mini-batches split across threads (each thread runs the forward and
// backward pass of its share into its own gradient), the gradients averaged, then one Adam
// step, itself split across the threads. Host-side only: it allocates at construction.
//
// With kl_tolerance > 0 each thread floors the KL of its own share of the batch; with two
// threads that is the floor on each half-batch mean rather than on the whole batch's.

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/vae/adam.hpp"
#include "algorithms/vae/vae_network.hpp"
#include "hal/base/split_mix.hpp"

namespace erm::vae {

struct TrainerConfig {
  int batch = 32;
  AdamConfig adam{};
  double kl_weight = 1.0;     // METHOD.md section 3: weight 1
  double kl_tolerance = 0.0;  // World Models' floor, nats per latent dimension (0.5 there)
  std::uint64_t seed = 1;     // the reparameterisation noise
  unsigned threads = 2;
};

struct BatchLoss {
  double squared_error = 0.0;  // per image, [0, 1] scale
  double kl = 0.0;             // per image, nats
};

class VaeTrainer {
 public:
  // `params`: kParameterCount values (initialise_parameters, or a checkpoint's).
  VaeTrainer(const TrainerConfig& config, std::vector<float> params);

  // One optimisation step on 1..batch frames (uint8 HWC, 12,288 values each).
  BatchLoss train_batch(std::span<const unsigned char* const> frames);

  // e_t of each frame (summed squared error on [0, 1], z = mu), appended to `errors`.
  void reconstruction_errors(std::span<const unsigned char* const> frames, std::vector<double>& errors);

  const std::vector<float>& parameters() const noexcept { return params_; }
  Adam& optimiser() noexcept { return adam_; }
  const TrainerConfig& config() const noexcept { return config_; }
  // Restarts the latent noise (e.g. per epoch, so a resumed run draws what the original would).
  void reseed_noise(std::uint64_t seed) noexcept { noise_rng_ = base::SplitMix64(seed); }

 private:
  struct Worker {
    std::vector<float> memory;  // the training workspace for a share of the batch
    std::vector<float> grad;    // this share's gradient (mean over its images)
    int images = 0;
    LossTerms loss{};
  };
  int share_capacity() const noexcept;
  template <class Task>
  void on_all_threads(Task&& task);

  TrainerConfig config_;
  std::vector<float> params_;
  Adam adam_;
  std::vector<Worker> workers_;
  base::SplitMix64 noise_rng_;
};

}  // namespace erm::vae
