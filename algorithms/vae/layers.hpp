#pragma once
// The VAE's layers on a batch, forward and backward, for float (training, inference) and double
// (the finite-difference tests). Tensors are row-major matrices "channels x (batch, pixels)":
// each channel's plane holds the batch's images one after the other (CNHW), so a whole batch
// goes through one GEMM per layer.
//
// A convolution is lowered (im2col): its patches become the columns of a matrix with
// patch_size() rows, and the layer is W * col. A transposed convolution is the adjoint: W^T * x
// gives the columns, which col2im scatters into the larger image. No zero insertion anywhere.

#include "algorithms/vae/vae_architecture.hpp"

namespace erm::vae {

// col (patch_size x batch * grid_pixels) <- the patches of image (image_channels x batch *
// image_size^2). Grid position (gy, gx) reads image rows stride*gy .. stride*gy + kernel - 1.
template <class S>
void im2col(const ConvLayer& layer, int batch, const S* image, S* col);

// image += the columns scattered back to where im2col read them (its adjoint).
template <class S>
void col2im_add(const ConvLayer& layer, int batch, const S* col, S* image);

// out <- layer(in) + bias. `col` is scratch of patch_size x batch * grid_pixels values, kept
// for the backward pass.
template <class S>
void conv_forward(const ConvLayer& layer, int batch, const S* weight, const S* bias, const S* in, S* col, S* out);

// Given dL/d(out): dL/dweight and dL/dbias (overwritten) and, if `grad_in` is not null,
// dL/d(in) (overwritten). `in` and `col` are what conv_forward used and left; `grad_col` is
// scratch of the col's size.
template <class S>
void conv_backward(const ConvLayer& layer, int batch, const S* weight, const S* in, const S* col,
                   const S* grad_out, S* grad_weight, S* grad_bias, S* grad_col, S* grad_in);

// out (out_features x batch) <- W in + bias, W row-major [out, in] as torch.nn.Linear.
template <class S>
void dense_forward(const DenseLayer& layer, int batch, const S* weight, const S* bias, const S* in, S* out);

template <class S>
void dense_backward(const DenseLayer& layer, int batch, const S* weight, const S* in, const S* grad_out,
                    S* grad_weight, S* grad_bias, S* grad_in);

// Element-wise activations over n values; the backward forms take the forward's output
// (ReLU: y > 0 passes the gradient; sigmoid: dy/dx = y (1 - y)).
template <class S>
void relu(S* values, std::size_t n);
template <class S>
void relu_backward(const S* out, S* grad, std::size_t n);
template <class S>
void sigmoid(S* values, std::size_t n);

}  // namespace erm::vae
