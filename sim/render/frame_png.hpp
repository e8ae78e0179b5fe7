#pragma once
// A camera frame as a PNG-ready image for the host tools (scale it up with cli::scale_nearest).

#include "hal/types/image.hpp"
#include "runtime/host/cli/png_io.hpp"

namespace erm::sim {

cli::RgbImage to_rgb_image(const hal::Image& frame);

}  // namespace erm::sim
