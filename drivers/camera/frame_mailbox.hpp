#pragma once
// The in-process camera: the simulator publishes each rendered frame, the firmware takes the
// newest one (latest wins, like PX4's uORB). One slot, held inline: a frame the firmware did
// not read before the next was published is overwritten and counted, never queued, because
// the tick wants the present scene, not a backlog.
//
// Not thread-safe, by design: simulator and firmware run on one thread, in lockstep. A camera
// in a separate process (shared memory) is a different driver behind the same port.

#include <cstdint>

#include "hal/base/status.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/types/image.hpp"

namespace erm::drivers {

class FrameMailbox final : public hal::CameraSource {
 public:
  // Copies `frame` (pixels, sequence, timestamp as given) into the slot. A frame still unread
  // there is overwritten and counted in overwritten_unread().
  void publish(const hal::Image& frame) noexcept;

  // ok with the newest frame, once per published frame; empty (out untouched) when nothing
  // new was published since the last ok; io_error while failed.
  base::Status try_read_latest(hal::Image& out) noexcept override;

  // Fault injection: a dead camera. Failure hides the slot but does not empty it: publishing
  // goes on, and after recovery the newest frame published meanwhile is returned (its
  // timestamp tells its age).
  void set_failed(bool failed) noexcept { failed_ = failed; }

  std::uint64_t published() const noexcept { return published_; }
  std::uint64_t overwritten_unread() const noexcept { return overwritten_unread_; }

 private:
  hal::Image slot_{};
  bool unread_ = false;
  bool failed_ = false;
  std::uint64_t published_ = 0;
  std::uint64_t overwritten_unread_ = 0;
};

}  // namespace erm::drivers
