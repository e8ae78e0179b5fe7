#include "algorithms/vae/layers.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstring>

namespace erm::vae {
namespace {

template <class S>
using RowMatrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class S>
using MatrixView = Eigen::Map<RowMatrix<S>>;
template <class S>
using ConstMatrixView = Eigen::Map<const RowMatrix<S>>;

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

// Sums each row of `grad` (rows x cols) into `bias_grad`: a bias is shared by a whole plane.
template <class S>
void row_sums(const S* grad, int rows, std::size_t cols, S* bias_grad) {
  for (int r = 0; r < rows; ++r) {
    const S* row = grad + sz(r) * cols;
    S sum = 0;
    for (std::size_t k = 0; k < cols; ++k) sum += row[k];
    bias_grad[r] = sum;
  }
}

template <class S>
void add_row_bias(S* values, int rows, std::size_t cols, const S* bias) {
  for (int r = 0; r < rows; ++r) {
    S* row = values + sz(r) * cols;
    const S b = bias[r];
    for (std::size_t k = 0; k < cols; ++k) row[k] += b;
  }
}

}  // namespace

template <class S>
void im2col(const ConvLayer& layer, int batch, const S* image, S* col) {
  const int k = layer.kernel, s = layer.stride, n = layer.image_size(), g = layer.grid_size();
  const std::size_t plane = sz(n * n);
  for (int c = 0; c < layer.image_channels(); ++c)
    for (int ky = 0; ky < k; ++ky)
      for (int kx = 0; kx < k; ++kx)
        for (int b = 0; b < batch; ++b) {
          const S* src = image + (sz(c) * sz(batch) + sz(b)) * plane + sz(ky * n + kx);
          for (int gy = 0; gy < g; ++gy) {
            const S* row = src + sz(gy * s * n);
            for (int gx = 0; gx < g; ++gx) col[gx] = row[gx * s];
            col += g;
          }
        }
}

template <class S>
void col2im_add(const ConvLayer& layer, int batch, const S* col, S* image) {
  const int k = layer.kernel, s = layer.stride, n = layer.image_size(), g = layer.grid_size();
  const std::size_t plane = sz(n * n);
  for (int c = 0; c < layer.image_channels(); ++c)
    for (int ky = 0; ky < k; ++ky)
      for (int kx = 0; kx < k; ++kx)
        for (int b = 0; b < batch; ++b) {
          S* dst = image + (sz(c) * sz(batch) + sz(b)) * plane + sz(ky * n + kx);
          for (int gy = 0; gy < g; ++gy) {
            S* row = dst + sz(gy * s * n);
            for (int gx = 0; gx < g; ++gx) row[gx * s] += col[gx];
            col += g;
          }
        }
}

template <class S>
void conv_forward(const ConvLayer& layer, int batch, const S* weight, const S* bias, const S* in, S* col, S* out) {
  const auto cols = static_cast<Eigen::Index>(sz(batch) * sz(layer.grid_pixels()));
  const Eigen::Index patch = layer.patch_size();
  const std::size_t out_plane = sz(batch) * sz(layer.out_pixels());
  if (!layer.transposed) {
    im2col(layer, batch, in, col);
    const ConstMatrixView<S> w(weight, layer.out_channels, patch);
    MatrixView<S>(out, layer.out_channels, cols).noalias() = w * ConstMatrixView<S>(col, patch, cols);
  } else {
    const ConstMatrixView<S> w(weight, layer.in_channels, patch);
    MatrixView<S>(col, patch, cols).noalias() = w.transpose() * ConstMatrixView<S>(in, layer.in_channels, cols);
    std::memset(out, 0, sizeof(S) * sz(layer.out_channels) * out_plane);
    col2im_add(layer, batch, col, out);
  }
  add_row_bias(out, layer.out_channels, out_plane, bias);
}

template <class S>
void conv_backward(const ConvLayer& layer, int batch, const S* weight, const S* in, const S* col,
                   const S* grad_out, S* grad_weight, S* grad_bias, S* grad_col, S* grad_in) {
  const auto cols = static_cast<Eigen::Index>(sz(batch) * sz(layer.grid_pixels()));
  const Eigen::Index patch = layer.patch_size();
  row_sums(grad_out, layer.out_channels, sz(batch) * sz(layer.out_pixels()), grad_bias);
  if (!layer.transposed) {
    const ConstMatrixView<S> g(grad_out, layer.out_channels, cols);
    MatrixView<S>(grad_weight, layer.out_channels, patch).noalias() =
        g * ConstMatrixView<S>(col, patch, cols).transpose();
    if (grad_in == nullptr) return;
    MatrixView<S>(grad_col, patch, cols).noalias() =
        ConstMatrixView<S>(weight, layer.out_channels, patch).transpose() * g;
    std::memset(grad_in, 0, sizeof(S) * sz(layer.in_channels) * sz(batch) * sz(layer.in_pixels()));
    col2im_add(layer, batch, grad_col, grad_in);
  } else {
    im2col(layer, batch, grad_out, grad_col);
    const ConstMatrixView<S> gc(grad_col, patch, cols);
    MatrixView<S>(grad_weight, layer.in_channels, patch).noalias() =
        ConstMatrixView<S>(in, layer.in_channels, cols) * gc.transpose();
    if (grad_in == nullptr) return;
    MatrixView<S>(grad_in, layer.in_channels, cols).noalias() =
        ConstMatrixView<S>(weight, layer.in_channels, patch) * gc;
  }
}

template <class S>
void dense_forward(const DenseLayer& layer, int batch, const S* weight, const S* bias, const S* in, S* out) {
  MatrixView<S>(out, layer.out_features, batch).noalias() =
      ConstMatrixView<S>(weight, layer.out_features, layer.in_features) *
      ConstMatrixView<S>(in, layer.in_features, batch);
  add_row_bias(out, layer.out_features, sz(batch), bias);
}

template <class S>
void dense_backward(const DenseLayer& layer, int batch, const S* weight, const S* in, const S* grad_out,
                    S* grad_weight, S* grad_bias, S* grad_in) {
  const ConstMatrixView<S> g(grad_out, layer.out_features, batch);
  row_sums(grad_out, layer.out_features, sz(batch), grad_bias);
  MatrixView<S>(grad_weight, layer.out_features, layer.in_features).noalias() =
      g * ConstMatrixView<S>(in, layer.in_features, batch).transpose();
  if (grad_in == nullptr) return;
  MatrixView<S>(grad_in, layer.in_features, batch).noalias() =
      ConstMatrixView<S>(weight, layer.out_features, layer.in_features).transpose() * g;
}

template <class S>
void relu(S* values, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) values[k] = values[k] > S(0) ? values[k] : S(0);
}

template <class S>
void relu_backward(const S* out, S* grad, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) grad[k] = out[k] > S(0) ? grad[k] : S(0);
}

template <class S>
void sigmoid(S* values, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) values[k] = S(1) / (S(1) + std::exp(-values[k]));
}

#define ERM_VAE_LAYERS(S)                                                                               \
  template void im2col<S>(const ConvLayer&, int, const S*, S*);                                         \
  template void col2im_add<S>(const ConvLayer&, int, const S*, S*);                                     \
  template void conv_forward<S>(const ConvLayer&, int, const S*, const S*, const S*, S*, S*);           \
  template void conv_backward<S>(const ConvLayer&, int, const S*, const S*, const S*, const S*, S*, S*, \
                                 S*, S*);                                                               \
  template void dense_forward<S>(const DenseLayer&, int, const S*, const S*, const S*, S*);             \
  template void dense_backward<S>(const DenseLayer&, int, const S*, const S*, const S*, S*, S*, S*);    \
  template void relu<S>(S*, std::size_t);                                                               \
  template void relu_backward<S>(const S*, S*, std::size_t);                                            \
  template void sigmoid<S>(S*, std::size_t);
ERM_VAE_LAYERS(float)
ERM_VAE_LAYERS(double)
#undef ERM_VAE_LAYERS

}  // namespace erm::vae
