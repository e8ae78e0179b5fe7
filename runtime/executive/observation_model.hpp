#pragma once
// The observation model: e_t of one camera frame (METHOD.md section 2). The supervisor sees only
// this interface, so the int8 VAE (the firmware's default), the float VAE (selectable) and the
// tests' fakes are interchangeable -- one virtual call per tick, no std::function.

#include <type_traits>
#include <utility>

#include "algorithms/detection/pixel_mask.hpp"
#include "algorithms/detection/reconstruction_error.hpp"
#include "hal/base/status.hpp"
#include "hal/types/image.hpp"

namespace erm::vae {
class FloatVae;
}
namespace erm::int8 {
class Int8Vae;
}

namespace erm::executive {

class ObservationModel {
 public:
  virtual ~ObservationModel() = default;

  // e_t (summed squared error on [0, 1], METHOD.md D1); a failure status (not_finite, ...) when there is no usable value.
  virtual base::Result<double> reconstruction_error(const hal::Image& frame) noexcept = 0;

  // e_t over `region` only, of `frame` as the last reconstruction_error(frame) reconstructed it
  // (the supervisor asks right after, for the same frame). A model without a reconstruction
  // image says invalid_argument.
  virtual base::Result<double> region_error(const hal::Image& frame, const detection::PixelMask& region) noexcept {
    (void)frame;
    (void)region;
    return base::Status::invalid_argument;
  }
};

// Adapts any model with `Result<double> reconstruction_error(const Image&) noexcept` -- both
// VAEs have exactly that call. A template, so this library links neither VAE: whoever
// instantiates it (erm-ecu, the experiments) includes and links the one it uses.
template <class Vae>
class VaeObservation final : public ObservationModel {
 public:
  explicit VaeObservation(Vae& vae) noexcept : vae_(vae) {}
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept override {
    return vae_.reconstruction_error(frame);
  }
  base::Result<double> region_error(const hal::Image& frame, const detection::PixelMask& region) noexcept override {
    return detection::region_reconstruction_error(frame.pixels, vae_.reconstruction(), region);
  }

 private:
  Vae& vae_;
};

// A VAE and its adapter, owned together: what the model loaders hand out.
template <class Vae>
class OwnedVaeObservation final : public ObservationModel {
 public:
  // Builds the VAE in place from what its constructor takes (the model, or its parameters).
  // Never a copy or move: the adapter refers to this object's own VAE.
  template <class Arg>
  requires(!std::is_same_v<std::remove_cvref_t<Arg>, OwnedVaeObservation>) explicit OwnedVaeObservation(Arg&& arg) : vae_(std::forward<Arg>(arg)), adapter_(vae_) {}
  OwnedVaeObservation(const OwnedVaeObservation&) = delete;
  OwnedVaeObservation& operator=(const OwnedVaeObservation&) = delete;
  base::Result<double> reconstruction_error(const hal::Image& frame) noexcept override {
    return adapter_.reconstruction_error(frame);
  }
  base::Result<double> region_error(const hal::Image& frame, const detection::PixelMask& region) noexcept override {
    return adapter_.region_error(frame, region);
  }

 private:
  Vae vae_;
  VaeObservation<Vae> adapter_;
};

using FloatVaeObservation = VaeObservation<vae::FloatVae>;  // include algorithms/vae/float_vae.hpp
using Int8VaeObservation = VaeObservation<int8::Int8Vae>;   // include algorithms/int8/int8_vae.hpp

}  // namespace erm::executive
