#include "algorithms/vae/vae_network.hpp"

#include <cmath>
#include <utility>

#include "algorithms/vae/layers.hpp"

namespace erm::vae {
namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

std::size_t out_values(const ConvLayer& l, int batch) { return sz(l.out_channels * l.out_pixels()) * sz(batch); }

}  // namespace

template <class S>
VaeNetwork<S>::VaeNetwork(int batch, std::span<S> memory) noexcept
    : batch_(batch), plan_(Workspace::plan(batch)), memory_(memory.data()) {}

template <class S>
void VaeNetwork<S>::load_images(std::span<const unsigned char* const> frames) noexcept {
  const std::size_t pixels = sz(kImageSize * kImageSize), b_count = sz(batch_);
  S* x = input();
  for (std::size_t b = 0; b < b_count; ++b)
    for (std::size_t p = 0; p < pixels; ++p)
      for (std::size_t c = 0; c < sz(kImageChannels); ++c)
        x[(c * b_count + b) * pixels + p] = static_cast<S>(frames[b][p * sz(kImageChannels) + c]) / S(255);
}

template <class S>
void VaeNetwork<S>::encode(const S* params, bool sample) noexcept {
  const S* in = input();
  for (std::size_t i = 0; i < 4; ++i) {
    const ConvLayer& l = kEncoderConvs[i];
    S* out = at(plan_.encoder_out[i]);
    conv_forward(l, batch_, params + weight_offset(l.name), params + bias_offset(l.name), in,
                 at(plan_.encoder_col[i]), out);
    relu(out, out_values(l, batch_));
    in = out;
  }
  // 256 x (B, 2 x 2) -> 1024 x B with each image's features in PyTorch's flatten order (c, y, x).
  const std::size_t b_count = sz(batch_), pixels = sz(kEncoderConvs[3].out_pixels());
  S* flat = at(plan_.flat);
  for (std::size_t c = 0; c < sz(kEncoderConvs[3].out_channels); ++c)
    for (std::size_t b = 0; b < b_count; ++b)
      for (std::size_t p = 0; p < pixels; ++p) flat[(c * pixels + p) * b_count + b] = in[(c * b_count + b) * pixels + p];

  S* mu = at(plan_.mu);
  S* logsigma = at(plan_.logsigma);
  dense_forward(kFcMu, batch_, params + weight_offset(kFcMu.name), params + bias_offset(kFcMu.name), flat, mu);
  dense_forward(kFcLogSigma, batch_, params + weight_offset(kFcLogSigma.name),
                params + bias_offset(kFcLogSigma.name), flat, logsigma);
  S* z = at(plan_.z);
  const S* eps = at(plan_.noise);
  const std::size_t n = sz(kLatentSize) * b_count;
  for (std::size_t k = 0; k < n; ++k) z[k] = sample ? mu[k] + std::exp(logsigma[k]) * eps[k] : mu[k];
}

template <class S>
void VaeNetwork<S>::decode(const S* params) noexcept {
  S* hidden = at(plan_.hidden);
  dense_forward(kFc1, batch_, params + weight_offset(kFc1.name), params + bias_offset(kFc1.name), at(plan_.z), hidden);
  relu(hidden, sz(kFlatSize) * sz(batch_));
  const S* in = hidden;  // 1024 x (B, 1 x 1): already the layout deconv1 reads
  for (std::size_t i = 0; i < 4; ++i) {
    const ConvLayer& l = kDecoderDeconvs[i];
    S* out = at(plan_.decoder_out[i]);
    conv_forward(l, batch_, params + weight_offset(l.name), params + bias_offset(l.name), in,
                 at(plan_.decoder_col[i]), out);
    if (i < 3)
      relu(out, out_values(l, batch_));
    else
      sigmoid(out, out_values(l, batch_));
    in = out;
  }
}

template <class S>
LossTerms VaeNetwork<S>::loss(double kl_weight, double kl_tolerance) const noexcept {
  const S* x = at(plan_.input);
  const S* y = reconstruction();
  const std::size_t n = sz(kImageValues) * sz(batch_);
  double sse = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = static_cast<double>(y[k]) - static_cast<double>(x[k]);
    sse += d * d;
  }
  const S* mu = at(plan_.mu);
  const S* logsigma = at(plan_.logsigma);
  double kl = 0.0;
  for (std::size_t k = 0; k < sz(kLatentSize) * sz(batch_); ++k) {
    const double m = mu[k], ls = logsigma[k];
    kl += -0.5 * (1.0 + 2.0 * ls - m * m - std::exp(2.0 * ls));
  }
  LossTerms terms;
  terms.squared_error = sse / batch_;
  terms.kl = kl / batch_;
  terms.total = terms.squared_error + kl_weight * std::max(terms.kl, kl_tolerance * kLatentSize);
  return terms;
}

template <class S>
void VaeNetwork<S>::backward(const S* params, S* grad, bool sample, double kl_weight, double kl_tolerance) noexcept {
  const S inv_batch = S(1) / static_cast<S>(batch_);
  S* g_out = at(plan_.grad_a);
  S* g_in = at(plan_.grad_b);
  S* g_col = at(plan_.grad_col);

  // d(mean SSE)/d(pre-sigmoid) = 2 (y - x) y (1 - y) / B.
  {
    const S* x = at(plan_.input);
    const S* y = reconstruction();
    for (std::size_t k = 0; k < sz(kImageValues) * sz(batch_); ++k)
      g_out[k] = S(2) * inv_batch * (y[k] - x[k]) * y[k] * (S(1) - y[k]);
  }
  for (std::size_t i = 4; i-- > 0;) {
    const ConvLayer& l = kDecoderDeconvs[i];
    const S* in = i > 0 ? at(plan_.decoder_out[i - 1]) : at(plan_.hidden);
    conv_backward(l, batch_, params + weight_offset(l.name), in, at(plan_.decoder_col[i]), g_out,
                  grad + weight_offset(l.name), grad + bias_offset(l.name), g_col, g_in);
    relu_backward(in, g_in, sz(l.in_channels * l.in_pixels()) * sz(batch_));
    std::swap(g_out, g_in);
  }
  S* g_z = at(plan_.grad_z);
  dense_backward(kFc1, batch_, params + weight_offset(kFc1.name), at(plan_.z), g_out, grad + weight_offset(kFc1.name),
                 grad + bias_offset(kFc1.name), g_z);

  // The latent: z = mu + sigma * eps (or z = mu), and the KL term unless floored.
  const bool kl_active = loss(kl_weight, kl_tolerance).kl >= kl_tolerance * kLatentSize;
  const S kl_scale = kl_active ? static_cast<S>(kl_weight) * inv_batch : S(0);
  const S* mu = at(plan_.mu);
  const S* logsigma = at(plan_.logsigma);
  const S* eps = at(plan_.noise);
  S* g_mu = at(plan_.grad_mu);
  S* g_ls = at(plan_.grad_logsigma);
  for (std::size_t k = 0; k < sz(kLatentSize) * sz(batch_); ++k) {
    const S sigma = std::exp(logsigma[k]);
    g_mu[k] = g_z[k] + kl_scale * mu[k];
    g_ls[k] = (sample ? g_z[k] * sigma * eps[k] : S(0)) + kl_scale * (sigma * sigma - S(1));
  }
  S* g_flat = at(plan_.grad_flat);
  const S* flat = at(plan_.flat);
  dense_backward(kFcMu, batch_, params + weight_offset(kFcMu.name), flat, g_mu, grad + weight_offset(kFcMu.name),
                 grad + bias_offset(kFcMu.name), g_flat);
  dense_backward(kFcLogSigma, batch_, params + weight_offset(kFcLogSigma.name), flat, g_ls,
                 grad + weight_offset(kFcLogSigma.name), grad + bias_offset(kFcLogSigma.name), g_in);
  const std::size_t b_count = sz(batch_), pixels = sz(kEncoderConvs[3].out_pixels());
  for (std::size_t c = 0; c < sz(kEncoderConvs[3].out_channels); ++c)
    for (std::size_t b = 0; b < b_count; ++b)
      for (std::size_t p = 0; p < pixels; ++p) {
        const std::size_t f = (c * pixels + p) * b_count + b;
        g_out[(c * b_count + b) * pixels + p] = g_flat[f] + g_in[f];
      }
  relu_backward(at(plan_.encoder_out[3]), g_out, out_values(kEncoderConvs[3], batch_));

  for (std::size_t i = 4; i-- > 0;) {
    const ConvLayer& l = kEncoderConvs[i];
    const S* in = i > 0 ? at(plan_.encoder_out[i - 1]) : at(plan_.input);
    conv_backward(l, batch_, params + weight_offset(l.name), in, at(plan_.encoder_col[i]), g_out,
                  grad + weight_offset(l.name), grad + bias_offset(l.name), g_col, i > 0 ? g_in : nullptr);
    if (i == 0) break;
    relu_backward(in, g_in, out_values(kEncoderConvs[i - 1], batch_));
    std::swap(g_out, g_in);
  }
}

template class VaeNetwork<float>;
template class VaeNetwork<double>;

}  // namespace erm::vae
