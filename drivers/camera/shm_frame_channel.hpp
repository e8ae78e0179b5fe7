#pragma once
// The camera between processes: a POSIX shared-memory frame channel. One writer (the simulator,
// or a camera process) publishes frames; any number of readers (erm-ecu's camera port) take the
// newest one. Latest wins, as with the in-process FrameMailbox: nothing is queued.
//
// Layout of the mapping (below): a header, then kShmSlotCount slots. The writer fills the slots
// in turn, so it never writes the newest complete slot, which is the one readers copy. Each slot
// has a seqlock (odd while written) and carries the frame's camera sequence number, capture time,
// the channel's publication number and a CRC-32 over all of them and the pixels. A reader copies
// the newest slot, and keeps the copy only if the seqlock was even and unchanged around it and the
// CRC matches: it returns whole frames or nothing, never blocks the writer and is never blocked.
//
// A writer that dies, even in the middle of a write, leaves the newest complete frame in place and
// never advances the newest publication again: readers see "no new frame" (Status::empty), the
// frame they hold ages, and the supervisor's frame timeout puts the vehicle in failsafe. A dead
// writer's half-written slot is never read (it is not the newest), and the next writer takes over
// its seqlock (see ShmFrameWriter::create).
//
// Both ends are created once at start-up (errors as one line naming the channel and errno); after
// that publish() and try_read_latest() allocate nothing and make no system call.
//
// Who may write the frames the firmware sees: /dev/shm is world-writable, so both ends refuse an
// object that is not a regular shared-memory object (a planted FIFO is opened non-blocking and
// refused, never waited on), that another user owns, or that its group or anyone may write. The
// writer creates the object with mode 0600. Deployment: the camera process and erm-ecu run as the
// same (dedicated) user. A reader survives an object shrunk under its mapping (SIGBUS caught by
// drivers/camera/bus_error_guard.hpp): a camera fault for good, never a dead firmware.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <sys/types.h>  // dev_t, ino_t

#include "hal/base/expected.hpp"
#include "hal/base/status.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/types/image.hpp"

struct stat;

namespace erm::drivers {

// ---- The layout in the mapping (layout version 1) ---------------------------------------------
// Shared with the tests, which corrupt it on purpose. Both ends must be built for the same ABI
// (one host: the channel never leaves the machine). Everything a reader reads while the writer
// may write is an atomic; the pixels are 64-bit words read and written with relaxed atomics, so
// a copy that races with the writer is a detected torn read, not undefined behaviour (Boehm,
// "Can seqlocks get along with programming language memory models?", 2012). Plain 32- and 64-bit
// atomics are ordinary loads on x86-64 and aarch64, so they work on the readers' read-only
// mapping (a 128-bit one would need a writable page).

inline constexpr std::uint32_t kShmMagic = 0x4552'4D43;  // "ERMC"
inline constexpr std::uint32_t kShmLayoutVersion = 1;
inline constexpr std::uint32_t kShmSlotCount = 4;      // what the writer creates
inline constexpr std::uint32_t kShmMaxSlotCount = 16;  // what a reader accepts (at least 2)
inline constexpr std::size_t kShmPixelWords = hal::kImageValues / 8;
static_assert(hal::kImageValues % 8 == 0);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free && std::atomic<std::uint64_t>::is_always_lock_free &&
              std::atomic<std::int64_t>::is_always_lock_free);

struct alignas(64) ShmHeader {  // a whole cache line: the slots after it start on their own
  // Stored last (release) when the writer sets the channel up: a reader that finds it has the
  // fields below as the writer wrote them.
  std::atomic<std::uint32_t> magic;
  std::uint32_t version;
  std::uint32_t slot_count;
  std::uint32_t slot_bytes;  // sizeof(ShmSlot)
  std::uint32_t width, height, channels;
  // The pid of the writer that set the channel up and will unlink it (0: a launcher did), so that
  // the next writer can tell a dead owner's channel from a launcher's (was `reserved`, always 0).
  std::uint32_t writer_pid;
  // The publication number (1, 2, ...) of the newest complete slot, 0 before the first; its slot
  // is (newest - 1) % slot_count. The one header field written after set-up.
  std::atomic<std::uint64_t> newest;
};

struct alignas(64) ShmSlot {
  std::atomic<std::uint32_t> seqlock;   // odd while the writer is writing this slot
  std::atomic<std::uint32_t> crc;       // shm_frame_crc() of the fields below and the pixels
  std::atomic<std::uint32_t> sequence;  // hal::Image::sequence, as the camera numbered it
  std::atomic<std::uint32_t> reserved;
  std::atomic<std::uint64_t> publication;                         // the channel's count: which publish() wrote this
  std::atomic<std::int64_t> timestamp_ns;                         // hal::Image::timestamp (monotonic time line)
  std::array<std::atomic<std::uint64_t>, kShmPixelWords> pixels;  // hal::Image::pixels, 8 per word
};

// The size of a channel with `slot_count` slots.
constexpr std::size_t shm_channel_bytes(std::uint32_t slot_count) noexcept {
  return sizeof(ShmHeader) + slot_count * sizeof(ShmSlot);
}

// The CRC-32 a slot carries: over the pixels, then sequence, timestamp and publication number
// (little-endian), so a slot whose fields came from two different frames fails it.
std::uint32_t shm_frame_crc(const std::uint8_t* pixels, std::uint32_t sequence, std::int64_t timestamp_ns,
                            std::uint64_t publication) noexcept;

// "erm-camera" or "/erm-camera" as the POSIX name "/erm-camera"; empty when `name` is not a valid
// name (empty, a '/' after the first character, longer than NAME_MAX).
std::string shm_channel_name(std::string_view name);

// Tests only: a function the writer or a reader calls in the middle of copying a frame's pixels
// (a test dies there, or waits for the writer to overwrite the slot). nullptr: no call.
using ShmTestHook = void (*)() noexcept;

// ---- The writer ---------------------------------------------------------------------------------

class ShmFrameWriter {
 public:
  // Opens or creates the channel `name` read-write and maps it. A new channel (or an empty one) is
  // set up with kShmSlotCount slots. An existing one -- left by a writer that died -- must pass the
  // readers' header check (its slot count is kept) and is taken over: publication numbers continue
  // from its newest, so its readers go on without reopening. One writer at a time: a second live writer is refused (an
  // exclusive flock on the object, released by the kernel when its holder dies). The header keeps
  // the pid of the writer that set the channel up; a channel whose writer is gone is reclaimed
  // (this writer unlinks it at its end), one a launcher set up stays the launcher's. Errors, one
  // line: "shared-memory camera '/erm-camera': shm_open: Permission denied (errno 13)".
  static base::Expected<std::unique_ptr<ShmFrameWriter>> create(std::string_view name);

  // Unmaps. Unlinks the name only if this writer created it: a name found existing belongs to
  // whoever set it up (a launcher, or the dead writer's operator, who may also hold it for
  // readers), so taking it away is not this writer's call. Readers that still map the channel
  // keep its last frame, which ages: the same as a dead writer.
  ~ShmFrameWriter();
  ShmFrameWriter(const ShmFrameWriter&) = delete;
  ShmFrameWriter& operator=(const ShmFrameWriter&) = delete;

  // Copies `frame` (pixels, sequence and timestamp as given) into the next slot and then makes it
  // the newest. Wait-free: a reader never holds the writer up.
  void publish(const hal::Image& frame) noexcept;

  const std::string& name() const noexcept { return name_; }
  bool created() const noexcept { return created_; }
  std::uint64_t published() const noexcept { return next_publication_ - first_publication_; }

  // Tests only: called by publish() with half of the pixels written and the slot's seqlock odd
  // (a test raises SIGKILL there, to die mid-write at a known point).
  void set_mid_write_hook_for_test(ShmTestHook hook) noexcept { mid_write_hook_ = hook; }

 private:
  ShmFrameWriter(std::string name, int fd, void* mapping, std::size_t bytes, bool created) noexcept;

  std::string name_;
  int fd_;  // kept open: it holds the writer lock
  ShmHeader* header_;
  ShmSlot* slots_;
  std::size_t mapping_bytes_;
  std::uint32_t slot_count_;
  bool created_;
  std::uint64_t first_publication_;
  std::uint64_t next_publication_;
  ShmTestHook mid_write_hook_ = nullptr;
};

// ---- The reader ---------------------------------------------------------------------------------

class ShmFrameReader final : public hal::CameraSource {
 public:
  // Copies of a slot that came out torn, per call, before the call gives up.
  static constexpr int kReadAttempts = 3;
  // Calls without a frame (empty or io_error) after which the reader looks whether its name now
  // names another channel -- the writer ended and a new one set the name up (a camera process
  // restarted) -- and maps that one instead: 1 s at 20 Hz, so a stalled writer costs a shm_open
  // and an fstat a second, never a blocking call or an allocation.
  static constexpr std::uint32_t kFollowAfterIdleReads = 20;

  // Opens the existing channel `name` read-only, maps it and checks its header (magic, layout
  // version, frame geometry, slot size and count, object size). Errors, one line naming the
  // channel: "shared-memory camera '/erm-camera': shm_open: No such file or directory (errno 2)",
  // "shared-memory camera '/x': layout version 2, expected 1".
  // `not_yet`, if given, tells a channel that is not there yet (no such name, or its writer has
  // not set it up) from one that is refused: worth waiting for, or not.
  static base::Expected<std::unique_ptr<ShmFrameReader>> open(std::string_view name, bool* not_yet = nullptr);

  ~ShmFrameReader() override;
  ShmFrameReader(const ShmFrameReader&) = delete;
  ShmFrameReader& operator=(const ShmFrameReader&) = delete;

  // The port's contract (hal/ports/camera_source.hpp): ok with the newest frame not yet returned;
  // empty, `out` untouched, when no newer one was published (nothing yet, or the writer stalled or
  // died); io_error, `out` untouched, when no whole frame could be copied: kReadAttempts torn
  // copies in a row (torn_reads()) or a consistent copy whose CRC is wrong (crc_errors()). Both
  // failures are transient for the port -- the next call tries again -- and the node counts them
  // as camera faults. After kFollowAfterIdleReads calls in a row without a frame it follows the
  // name to a new channel (reattachments()). Never blocks, never allocates.
  base::Status try_read_latest(hal::Image& out) noexcept override;

  const std::string& name() const noexcept { return name_; }
  std::uint32_t slot_count() const noexcept { return slot_count_; }
  std::uint64_t torn_reads() const noexcept { return torn_reads_; }    // calls given up as torn
  std::uint64_t torn_copies() const noexcept { return torn_copies_; }  // copies retried or given up
  std::uint64_t crc_errors() const noexcept { return crc_errors_; }
  std::uint64_t bus_errors() const noexcept { return bus_errors_; }        // the object shrank under the mapping
  std::uint64_t reattachments() const noexcept { return reattachments_; }  // new channels followed to

  // Tests only: called with half of a slot's pixels copied (a test waits there until the writer
  // has overwritten the slot, as if this reader had been preempted: a torn copy for certain).
  void set_mid_copy_hook_for_test(ShmTestHook hook) noexcept { mid_copy_hook_ = hook; }

 private:
  ShmFrameReader(std::string name, const void* mapping, std::size_t bytes, const struct stat& object) noexcept;
  void attach(const void* mapping, std::size_t bytes, const struct stat& object) noexcept;
  bool follow_name() noexcept;                          // true: another channel is mapped now
  base::Status guarded_read(hal::Image& out) noexcept;  // read_newest() under the SIGBUS guard
  base::Status read_newest(hal::Image& out) noexcept;

  std::string name_;
  const ShmHeader* header_ = nullptr;
  const ShmSlot* slots_ = nullptr;
  std::size_t mapping_bytes_ = 0;
  std::uint32_t slot_count_ = 0;
  dev_t device_ = 0;  // the mapped object's identity: its name may come to name another
  ino_t inode_ = 0;
  std::uint32_t idle_reads_ = 0;  // calls in a row without a frame
  std::uint64_t reattachments_ = 0;
  std::uint64_t last_publication_ = 0;  // of the frame last returned
  std::uint64_t torn_reads_ = 0;
  std::uint64_t torn_copies_ = 0;
  std::uint64_t crc_errors_ = 0;
  std::uint64_t bus_errors_ = 0;
  bool broken_ = false;  // a load faulted: the mapping is never touched again
  ShmTestHook mid_copy_hook_ = nullptr;
  hal::Image copy_{};  // a slot is copied here and checked before `out` is touched
};

}  // namespace erm::drivers
