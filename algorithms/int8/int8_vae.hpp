#pragma once
// Int8 inference of the VAE on one camera frame, as the firmware runs it: encode to mu, decode,
// and e_t between the frame and the uint8 reconstruction.
//
// Construction prepares the model once (allocates): weights reordered for the kernels' layouts
// and packed for the chosen ISA into one contiguous block, zero-point corrections folded into
// the biases. A frame then runs in a fixed arena sized at compile time from the architecture:
// no heap, no exceptions, bounded loops.
//
// Activations are stored channel-last (HWC), each value as uint8 = int8 value + 128, which is
// the kernels' operand (gemm.hpp). A convolution's patch is then kernel rows of contiguous bytes
// (im2col by memcpy); a transposed convolution multiplies each input pixel by the weights of
// all its kernel taps and scatter-adds the int32 products into its output window
// (no zero insertion), one input row at a time.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/int8/gemm.hpp"
#include "algorithms/int8/int8_model.hpp"
#include "hal/base/status.hpp"
#include "hal/types/image.hpp"

namespace erm::int8 {

namespace arena {
constexpr std::size_t activation_values() {
  std::size_t n = vae::kImageValues;
  for (const auto& l : kLayers) n += l.output_count();
  return n;
}
constexpr std::size_t patch_values() {  // the largest conv's P_out x patch
  std::size_t n = 0;
  for (const auto& l : kLayers)
    if (l.kind == LayerKind::conv)
      n = std::max(n, static_cast<std::size_t>(l.conv.out_pixels()) * static_cast<std::size_t>(l.conv.patch_size()));
  return n;
}
constexpr std::size_t product_values() {  // the largest GEMM output: a conv's, or one input row of a deconv's
  std::size_t n = 0;
  for (const auto& l : kLayers) {
    if (l.kind == LayerKind::conv) n = std::max(n, l.output_count());
    if (l.kind == LayerKind::dense) n = std::max(n, static_cast<std::size_t>(l.dense.out_features));
    if (l.kind == LayerKind::deconv)
      n = std::max(n, static_cast<std::size_t>(l.conv.in_size) * static_cast<std::size_t>(l.conv.patch_size()));
  }
  return n;
}
constexpr std::size_t accumulator_values() {  // the largest deconv output
  std::size_t n = 0;
  for (const auto& l : kLayers)
    if (l.kind == LayerKind::deconv) n = std::max(n, l.output_count());
  return n;
}
}  // namespace arena

class Int8Vae {
 public:
  explicit Int8Vae(const Int8Model& model, KernelIsa isa = best_isa());

  KernelIsa isa() const noexcept { return kernel_->isa; }

  // Reconstructs `frame`, returns e_t (summed squared error on [0, 1]; the sum exact in integers).
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept;

  // The last frame's reconstruction, uint8 HWC (hal::Image's layout), and its latent.
  std::span<const std::uint8_t> reconstruction() const noexcept { return reconstruction_; }
  std::array<float, vae::kLatentSize> mu() const noexcept;
  // A layer's last output as stored (uint8 = int8 + 128, HWC), for accuracy reports.
  std::span<const std::uint8_t> layer_output(std::size_t layer) const noexcept;

 private:
  struct Prepared {
    std::size_t weights = 0;                                      // offset into weights_ (packed for the kernel)
    std::size_t bias = 0;                                         // offset into biases_: per output channel, zero points folded in
    std::size_t tap_correction = 0;                               // deconv: per GEMM column, into biases_
    std::size_t multiplier = 0, left_shift = 0, right_shift = 0;  // per output channel, into biases_
    bool has_tap_correction = false;
    std::int32_t output_zero_point = 0, lo = -128;
    int gemm_cols = 0, gemm_depth = 0;
  };
  void prepare(std::size_t layer);
  void run_conv(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept;
  void run_dense(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept;
  void run_deconv(std::size_t layer, const std::uint8_t* in, std::uint8_t* out) noexcept;
  void requantize_row(std::size_t layer, std::size_t channel_count, const std::int32_t* acc, std::uint8_t* out) noexcept;

  Int8Model model_;  // its quantisation parameters; the weights are released once packed
  const GemmKernel* kernel_;
  std::array<Prepared, kLayerCount> prepared_{};
  std::array<std::size_t, kLayerCount + 1> activation_offset_{};  // [0]: the input
  std::vector<std::int8_t> weights_;
  std::vector<std::int32_t> biases_;  // biases, corrections, requantisation parameters

  std::array<std::uint8_t, arena::activation_values()> activations_{};
  std::array<std::uint8_t, arena::patch_values()> patches_{};
  std::array<std::int32_t, arena::product_values()> products_{};
  std::array<std::int32_t, arena::accumulator_values()> accumulators_{};
  std::array<std::uint8_t, vae::kImageValues> reconstruction_{};
};

}  // namespace erm::int8
