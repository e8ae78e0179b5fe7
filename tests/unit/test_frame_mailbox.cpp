// The in-process camera: once per published frame, latest wins, overwrites counted, the copy
// is the published frame, and a dead camera is an io_error that recovery clears.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "drivers/camera/frame_mailbox.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/types/image.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::Status;
using erm::drivers::FrameMailbox;
using erm::hal::Image;
using erm::hal::TimePoint;
using namespace std::chrono_literals;

namespace {

// A frame whose pixels, sequence and timestamp all follow from `n`.
void fill_frame(Image& frame, std::uint32_t n) {
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = static_cast<std::uint8_t>(i * 31 + n);
  frame.sequence = n;
  frame.timestamp = TimePoint{std::chrono::milliseconds(50 * static_cast<std::int64_t>(n))};
}

bool is_frame(const Image& frame, std::uint32_t n) {
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) {
    if (frame.pixels[i] != static_cast<std::uint8_t>(i * 31 + n)) return false;
  }
  return frame.sequence == n && frame.timestamp == TimePoint{std::chrono::milliseconds(50 * static_cast<std::int64_t>(n))};
}

using erm::test::opaque;

// The images are 12 KiB each: on the heap, made before any allocation scope.
struct Frames {
  Image published;
  Image read;
  Image untouched;
};

}  // namespace

TEST_CASE("a published frame is read once, then the mailbox is empty", "[drivers][camera]") {
  auto frames = std::make_unique<Frames>();
  FrameMailbox mailbox;
  erm::hal::CameraSource& camera = mailbox;

  REQUIRE(camera.try_read_latest(frames->read) == Status::empty);
  fill_frame(frames->published, 3);
  mailbox.publish(frames->published);
  REQUIRE(mailbox.published() == 1);
  REQUIRE(camera.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 3));

  // Empty leaves `out` as it was.
  fill_frame(frames->read, 200);
  REQUIRE(camera.try_read_latest(frames->read) == Status::empty);
  REQUIRE(is_frame(frames->read, 200));
  REQUIRE(mailbox.overwritten_unread() == 0);
}

TEST_CASE("the copy is the published frame, not a view of the caller's", "[drivers][camera]") {
  auto frames = std::make_unique<Frames>();
  FrameMailbox mailbox;
  fill_frame(frames->published, 9);
  frames->published.at(63, 63, 2) = 0xAB;  // the last value: the whole image was copied
  mailbox.publish(frames->published);
  fill_frame(frames->published, 10);  // the renderer reuses its buffer after publishing
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::ok);
  REQUIRE(frames->read.sequence == 9);
  REQUIRE(frames->read.timestamp == TimePoint{450ms});
  REQUIRE(frames->read.at(63, 63, 2) == 0xAB);
  REQUIRE(frames->read.at(0, 0, 0) == 9);
  REQUIRE(frames->read.at(31, 17, 1) == static_cast<std::uint8_t>(Image::index(31, 17, 1) * 31 + 9));
}

TEST_CASE("latest wins and every unread frame overwritten is counted", "[drivers][camera]") {
  auto frames = std::make_unique<Frames>();
  FrameMailbox mailbox;
  for (std::uint32_t n = 1; n <= 4; ++n) {
    fill_frame(frames->published, n);
    mailbox.publish(frames->published);
  }
  REQUIRE(mailbox.published() == 4);
  REQUIRE(mailbox.overwritten_unread() == 3);
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 4));
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::empty);

  // A frame that was read is not "overwritten unread" when the next arrives.
  fill_frame(frames->published, 5);
  mailbox.publish(frames->published);
  REQUIRE(mailbox.overwritten_unread() == 3);
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 5));
  REQUIRE(mailbox.published() == 5);
}

TEST_CASE("a failed camera is an io_error until it recovers", "[drivers][camera]") {
  auto frames = std::make_unique<Frames>();
  FrameMailbox mailbox;
  fill_frame(frames->published, 1);
  mailbox.publish(frames->published);

  mailbox.set_failed(true);
  fill_frame(frames->untouched, 100);
  frames->read = frames->untouched;
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::io_error);
  REQUIRE(is_frame(frames->read, 100));                                // out untouched
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::io_error);  // stays failed

  // Publishing goes on while failed; the newest frame is what recovery shows.
  fill_frame(frames->published, 2);
  mailbox.publish(frames->published);
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::io_error);
  REQUIRE(mailbox.published() == 2);
  REQUIRE(mailbox.overwritten_unread() == 1);

  mailbox.set_failed(false);
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 2));
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::empty);
  fill_frame(frames->published, 3);
  mailbox.publish(frames->published);
  REQUIRE(mailbox.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 3));
}

TEST_CASE("publishing and reading allocate nothing", "[drivers][camera][alloc]") {
  auto frames = std::make_unique<Frames>();
  auto mailbox = std::make_unique<FrameMailbox>();
  fill_frame(frames->published, 0);

  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    mailbox->publish(frames->published);
    delete static_cast<int*>(opaque(new int(1)));
    (void)mailbox->try_read_latest(frames->read);
    REQUIRE(control.allocations() >= 1);
  }

  std::uint32_t mismatches = 0;
  erm::test::AllocationScope scope;
  for (std::uint32_t n = 1; n <= 5'000; ++n) {
    frames->published.sequence = n;
    mailbox->publish(frames->published);
    if (n % 2 == 0) mailbox->publish(frames->published);  // an overwrite every other frame
    if (mailbox->try_read_latest(frames->read) != Status::ok || frames->read.sequence != n) ++mismatches;
    if (mailbox->try_read_latest(frames->read) != Status::empty) ++mismatches;
  }
  mailbox->set_failed(true);
  if (mailbox->try_read_latest(frames->read) != Status::io_error) ++mismatches;
  mailbox->set_failed(false);
  const std::uint64_t allocations = scope.allocations();

  REQUIRE(allocations == 0);
  REQUIRE(mismatches == 0);
  REQUIRE(mailbox->published() == 1 + 5'000 + 2'500);
  REQUIRE(mailbox->overwritten_unread() == 2'500);
}
