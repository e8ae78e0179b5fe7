#pragma once
// The VAE's forward and backward pass on a batch of images, on caller-provided memory.
//
// Every buffer's size follows from the architecture and the batch size (Workspace::plan is
// constexpr), so float inference keeps a fixed-size array and allocates nothing, and training
// allocates its workspace once. Parameters live in one block in the port's state_dict order
// (vae_architecture.hpp).
//
// The loss is the port's, per image: summed squared error over the 12,288 values in [0, 1]
// plus kl_weight * KL(N(mu, sigma) || N(0, 1)); the batch loss is its mean over the batch.
// With kl_tolerance > 0 the batch-mean KL is floored at kl_tolerance * 32 nats, as in the
// original World Models code (the floor has no gradient).

#include <algorithm>
#include <cstddef>
#include <span>

#include "algorithms/vae/vae_architecture.hpp"

namespace erm::vae {

struct Workspace {
  // Offsets, in values, of each buffer; `forward_end` is all inference needs.
  std::size_t input = 0;  // 3 x B x 4096, values in [0, 1]
  std::array<std::size_t, 4> encoder_col{}, encoder_out{};
  std::size_t flat = 0;                                     // 1024 x B: encoder output per image (c, y, x)
  std::size_t mu = 0, logsigma = 0, noise = 0, z = 0;       // 32 x B each
  std::size_t hidden = 0;                                   // 1024 x B: decoder.fc1 after ReLU
  std::array<std::size_t, 4> decoder_col{}, decoder_out{};  // decoder_out[3]: the reconstruction
  std::size_t forward_end = 0;
  std::size_t grad_a = 0, grad_b = 0, grad_col = 0;  // backward scratch, sized for the largest layer
  std::size_t grad_flat = 0, grad_mu = 0, grad_logsigma = 0, grad_z = 0;
  std::size_t end = 0;

  static constexpr Workspace plan(int batch) {
    Workspace w;
    const auto b = static_cast<std::size_t>(batch);
    std::size_t at = 0;
    auto take = [&](std::size_t values) {
      const std::size_t start = at;
      at += (values + 15) / 16 * 16;  // 64-byte aligned starts for float
      return start;
    };
    std::size_t largest_out = 0, largest_col = 0;
    auto col_of = [&](const ConvLayer& l) { return static_cast<std::size_t>(l.patch_size() * l.grid_pixels()) * b; };
    auto out_of = [&](const ConvLayer& l) { return static_cast<std::size_t>(l.out_channels * l.out_pixels()) * b; };
    w.input = take(static_cast<std::size_t>(kImageValues) * b);
    for (std::size_t i = 0; i < 4; ++i) {
      const ConvLayer& l = kEncoderConvs[i];
      w.encoder_col[i] = take(col_of(l));
      w.encoder_out[i] = take(out_of(l));
      largest_out = std::max(largest_out, out_of(l));
      largest_col = std::max(largest_col, col_of(l));
    }
    w.flat = take(kFlatSize * b);
    w.mu = take(kLatentSize * b);
    w.logsigma = take(kLatentSize * b);
    w.noise = take(kLatentSize * b);
    w.z = take(kLatentSize * b);
    w.hidden = take(kFlatSize * b);
    for (std::size_t i = 0; i < 4; ++i) {
      const ConvLayer& l = kDecoderDeconvs[i];
      w.decoder_col[i] = take(col_of(l));
      w.decoder_out[i] = take(out_of(l));
      largest_out = std::max(largest_out, out_of(l));
      largest_col = std::max(largest_col, col_of(l));
    }
    w.forward_end = at;
    w.grad_a = take(largest_out);
    w.grad_b = take(largest_out);
    w.grad_col = take(largest_col);
    w.grad_flat = take(kFlatSize * b);
    w.grad_mu = take(kLatentSize * b);
    w.grad_logsigma = take(kLatentSize * b);
    w.grad_z = take(kLatentSize * b);
    w.end = at;
    return w;
  }
};

struct LossTerms {
  double squared_error = 0.0;  // summed over pixels, mean over the batch ([0, 1] scale)
  double kl = 0.0;             // nats, mean over the batch, before any floor
  double total = 0.0;          // what the gradient is of
};

template <class S>
class VaeNetwork {
 public:
  // `memory` must hold Workspace::plan(batch).forward_end values (inference) or .end (training).
  VaeNetwork(int batch, std::span<S> memory) noexcept;

  int batch() const noexcept { return batch_; }
  S* input() noexcept { return at(plan_.input); }
  S* noise() noexcept { return at(plan_.noise); }
  const S* mu() const noexcept { return at(plan_.mu); }
  const S* logsigma() const noexcept { return at(plan_.logsigma); }
  const S* reconstruction() const noexcept { return at(plan_.decoder_out[3]); }
  S* workspace(std::size_t offset) noexcept { return at(offset); }
  const Workspace& plan() const noexcept { return plan_; }

  // Fills input() from uint8 HWC frames (hal::Image's layout), scaled to [0, 1].
  void load_images(std::span<const unsigned char* const> frames) noexcept;

  // z = mu + exp(logsigma) * noise() if `sample`, else z = mu.
  void encode(const S* params, bool sample) noexcept;
  void decode(const S* params) noexcept;
  void forward(const S* params, bool sample) noexcept {
    encode(params, sample);
    decode(params);
  }

  LossTerms loss(double kl_weight, double kl_tolerance) const noexcept;

  // Gradient of loss().total with respect to the parameters, overwriting `grad` (one value per
  // parameter). Needs the training workspace and the forward pass just run with `sample`.
  void backward(const S* params, S* grad, bool sample, double kl_weight, double kl_tolerance) noexcept;

 private:
  S* at(std::size_t offset) const noexcept { return memory_ + offset; }

  int batch_;
  Workspace plan_;
  S* memory_;
};

extern template class VaeNetwork<float>;
extern template class VaeNetwork<double>;

}  // namespace erm::vae
