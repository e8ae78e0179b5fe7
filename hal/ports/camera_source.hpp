#pragma once
// Camera port: where the tick gets its frame. Non-blocking: the tick asks for the newest frame
// and is told when none has arrived since the last call, so a stalled camera shows up as an
// ageing timestamp (the supervisor's timeout), never as a blocked tick.

#include "hal/base/status.hpp"
#include "hal/types/image.hpp"

namespace erm::hal {

class CameraSource {
 public:
  virtual ~CameraSource() = default;

  // Copies the newest frame not yet returned into `out` and returns ok; returns empty (and
  // leaves `out` untouched) when there is none; io_error when the source has failed.
  virtual base::Status try_read_latest(Image& out) noexcept = 0;
};

}  // namespace erm::hal
