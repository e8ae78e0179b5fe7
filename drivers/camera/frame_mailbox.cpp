#include "drivers/camera/frame_mailbox.hpp"

namespace erm::drivers {

void FrameMailbox::publish(const hal::Image& frame) noexcept {
  if (unread_) ++overwritten_unread_;
  slot_ = frame;
  unread_ = true;
  ++published_;
}

base::Status FrameMailbox::try_read_latest(hal::Image& out) noexcept {
  if (failed_) return base::Status::io_error;
  if (!unread_) return base::Status::empty;
  out = slot_;
  unread_ = false;
  return base::Status::ok;
}

}  // namespace erm::drivers
