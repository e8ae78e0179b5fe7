#pragma once
// How much of a camera frame is finer than a few pixels, on the e_t scale: the summed squared
// difference (over all 12,288 values on [0, 1], as METHOD.md section 2's e_t) between the frame
// and its own 3 x 3 box blur, edges replicated. A reconstruction that keeps nothing finer than
// about three pixels pays about this much on the frame: a scale for the VAE's nominal e_t that
// depends on the frames alone (erm-sim error-profile reports both). Where the VAE's error is far
// above it, the view itself is what the VAE has not learnt, not its fine detail.

#include "hal/types/image.hpp"

namespace erm::sim {

double box_blur_3x3_error(const hal::Image& frame) noexcept;

}  // namespace erm::sim
