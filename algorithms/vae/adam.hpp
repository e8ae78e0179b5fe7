#pragma once
// Adam (Kingma & Ba 2015) exactly as torch.optim.Adam computes it (no weight decay, no
// amsgrad), so that learning rates carry over from the PyTorch port:
//   m = b1 m + (1 - b1) g,  v = b2 v + (1 - b2) g^2
//   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)

#include <cstdint>
#include <span>
#include <vector>

namespace erm::vae {

struct AdamConfig {
  double learning_rate = 1e-3;  // torch's default, and the port's
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

class Adam {
 public:
  Adam(std::size_t parameters, AdamConfig config);

  // One update of `params` by `grad` (same length as the constructor's count); `part` and
  // `parts` split the parameters so several threads can share one step.
  void step(std::span<float> params, std::span<const float> grad, unsigned part = 0, unsigned parts = 1) noexcept;
  // Call once per step, after every part of it.
  void finish_step() noexcept { ++steps_; }

  std::uint64_t steps() const noexcept { return steps_; }
  // The moment estimates, for checkpoints.
  std::vector<float>& first_moment() noexcept { return m_; }
  std::vector<float>& second_moment() noexcept { return v_; }
  void set_steps(std::uint64_t steps) noexcept { steps_ = steps; }

 private:
  AdamConfig config_;
  std::vector<float> m_, v_;
  std::uint64_t steps_ = 0;
};

}  // namespace erm::vae
