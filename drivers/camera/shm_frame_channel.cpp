#include "drivers/camera/shm_frame_channel.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <new>
#include <optional>
#include <span>

#include "drivers/camera/bus_error_guard.hpp"
#include "hal/base/crc32.hpp"
#include "hal/base/little_endian.hpp"
#include "hal/base/message_text.hpp"

namespace erm::drivers {
namespace {

using Writer = base::Expected<std::unique_ptr<ShmFrameWriter>>;
using Reader = base::Expected<std::unique_ptr<ShmFrameReader>>;

std::string problem(std::string_view name, std::string_view what) {
  return "shared-memory camera " + base::quote(name) + ": " + std::string(what);
}

std::string errno_text(const char* call, int error) {
  return std::string(call) + ": " + std::strerror(error) + " (errno " + std::to_string(error) + ")";
}

std::string invalid_name(std::string_view name) {
  return problem(name, "not a POSIX shared-memory name (1 to " + std::to_string(NAME_MAX) + " characters, no '/' but a leading one)");
}

// What is wrong with the channel whose header is `h`, in an object of `bytes` bytes (at least a
// header): the first check it fails. Allocates nothing (the reader follows its name on the tick
// path); layout_problem() says it in words.
enum class LayoutFault { none,
                         magic,
                         version,
                         geometry,
                         slot_bytes,
                         slot_count,
                         size };

LayoutFault layout_fault(const ShmHeader& h, std::size_t bytes) noexcept {
  // Acquire: pairs with the writer's release store of the magic after the other fields.
  if (h.magic.load(std::memory_order_acquire) != kShmMagic) return LayoutFault::magic;
  if (h.version != kShmLayoutVersion) return LayoutFault::version;
  if (h.width != hal::kImageWidth || h.height != hal::kImageHeight || h.channels != hal::kImageChannels) return LayoutFault::geometry;
  if (h.slot_bytes != sizeof(ShmSlot)) return LayoutFault::slot_bytes;
  if (h.slot_count < 2 || h.slot_count > kShmMaxSlotCount) return LayoutFault::slot_count;
  if (bytes != shm_channel_bytes(h.slot_count)) return LayoutFault::size;
  return LayoutFault::none;
}

std::optional<std::string> layout_problem(const ShmHeader& h, std::size_t bytes) {
  switch (layout_fault(h, bytes)) {
    case LayoutFault::none:
      return std::nullopt;
    case LayoutFault::magic: {
      char text[80];
      std::snprintf(text, sizeof text, "not a frame channel (magic 0x%08X, expected 0x%08X)", h.magic.load(std::memory_order_relaxed),
                    kShmMagic);
      return text;
    }
    case LayoutFault::version:
      return "layout version " + std::to_string(h.version) + ", expected " + std::to_string(kShmLayoutVersion);
    case LayoutFault::geometry:
      return "frames of " + std::to_string(h.width) + "x" + std::to_string(h.height) + "x" + std::to_string(h.channels) +
             ", expected " + std::to_string(hal::kImageWidth) + "x" + std::to_string(hal::kImageHeight) + "x" +
             std::to_string(hal::kImageChannels);
    case LayoutFault::slot_bytes:
      return "slots of " + std::to_string(h.slot_bytes) + " bytes, expected " + std::to_string(sizeof(ShmSlot));
    case LayoutFault::slot_count:
      return std::to_string(h.slot_count) + " slots, expected 2 to " + std::to_string(kShmMaxSlotCount);
    case LayoutFault::size:
      return std::to_string(bytes) + " bytes, expected " + std::to_string(shm_channel_bytes(h.slot_count)) + " for " +
             std::to_string(h.slot_count) + " slots";
  }
  return std::nullopt;
}

// The object behind `fd` must be a regular shared-memory object of this user that no one else may
// write: /dev/shm is world-writable, so anyone could plant a FIFO there (which would block an
// open) or an object of their own (and write the frames the firmware sees).
enum class OwnershipFault { none,
                            not_regular,
                            foreign_owner,
                            writable };

OwnershipFault ownership_fault(const struct stat& st) noexcept {
  if (!S_ISREG(st.st_mode)) return OwnershipFault::not_regular;
  if (st.st_uid != ::geteuid()) return OwnershipFault::foreign_owner;
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) return OwnershipFault::writable;
  return OwnershipFault::none;
}

std::optional<std::string> ownership_problem(const struct stat& st) {
  switch (ownership_fault(st)) {
    case OwnershipFault::none:
      return std::nullopt;
    case OwnershipFault::not_regular:
      return std::string("not a shared-memory object (a FIFO, a device or a directory)");
    case OwnershipFault::foreign_owner:
      return "owned by uid " + std::to_string(st.st_uid) + ", not by this process's user (uid " + std::to_string(::geteuid()) + ")";
    case OwnershipFault::writable: {
      char text[80];
      std::snprintf(text, sizeof text, "mode 0%03o: writable by its group or by anyone", static_cast<unsigned>(st.st_mode & 0777));
      return text;
    }
  }
  return std::nullopt;
}

// The writer that set a channel up is gone (its pid, kept in the header, names no process).
bool writer_gone(std::uint32_t pid) { return pid != 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

std::string too_small(std::size_t bytes) {
  return std::to_string(bytes) + " bytes, too small for a frame channel's header (" + std::to_string(sizeof(ShmHeader)) + ")";
}

void* map(int fd, std::size_t bytes, int protection) noexcept {
  void* mapping = ::mmap(nullptr, bytes, protection, MAP_SHARED, fd, 0);
  return mapping == MAP_FAILED ? nullptr : mapping;
}

// Pixels as native-order 64-bit words, moved with relaxed atomics (see the layout's comment).
void store_pixels(ShmSlot& slot, const std::uint8_t* pixels, std::size_t from_word, std::size_t to_word) noexcept {
  for (std::size_t i = from_word; i < to_word; ++i) {
    std::uint64_t word = 0;
    std::memcpy(&word, pixels + 8 * i, sizeof word);
    slot.pixels[i].store(word, std::memory_order_relaxed);
  }
}

void load_pixels(const ShmSlot& slot, std::uint8_t* pixels, std::size_t from_word, std::size_t to_word) noexcept {
  for (std::size_t i = from_word; i < to_word; ++i) {
    const std::uint64_t word = slot.pixels[i].load(std::memory_order_relaxed);
    std::memcpy(pixels + 8 * i, &word, sizeof word);
  }
}

}  // namespace

std::uint32_t shm_frame_crc(const std::uint8_t* pixels, std::uint32_t sequence, std::int64_t timestamp_ns,
                            std::uint64_t publication) noexcept {
  std::uint8_t tail[20];
  base::store_le(sequence, tail);
  base::store_le(static_cast<std::uint64_t>(timestamp_ns), tail + 4);
  base::store_le(publication, tail + 12);
  const std::uint32_t crc = base::crc32_update(0, std::span<const std::uint8_t>(pixels, hal::kImageValues));
  return base::crc32_update(crc, tail);
}

std::string shm_channel_name(std::string_view name) {
  if (!name.empty() && name.front() == '/') name.remove_prefix(1);
  if (name.empty() || name.size() > NAME_MAX || name.find('/') != std::string_view::npos) return {};
  return "/" + std::string(name);
}

// ---- Writer -------------------------------------------------------------------------------------

Writer ShmFrameWriter::create(std::string_view name) {
  const std::string channel = shm_channel_name(name);
  if (channel.empty()) return Writer::failure(invalid_name(name));

  // O_EXCL first, so that we know whether the name is ours to unlink at the end. 0600: the
  // channel is this user's alone (readers run as the same user; docs in the header). Non-blocking:
  // a FIFO planted at the name must not hang the open.
  bool created = true;
  int fd = ::shm_open(channel.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NONBLOCK, 0600);
  if (fd < 0 && errno == EEXIST) {
    created = false;
    fd = ::shm_open(channel.c_str(), O_RDWR | O_NONBLOCK, 0);
  }
  if (fd < 0) return Writer::failure(problem(channel, errno_text("shm_open", errno)));
  const auto fail = [&](const std::string& what) {  // `what` is formatted before close() moves errno
    ::close(fd);
    if (created) ::shm_unlink(channel.c_str());
    return Writer::failure(problem(channel, what));
  };
  // The umask may have taken bits away, never added any; fchmod makes 0600 exact.
  if (created && ::fchmod(fd, 0600) != 0) return fail(errno_text("fchmod", errno));

  // One writer: two would interleave their slots and seqlocks. Non-blocking, so a second writer
  // fails at start-up instead of hanging there.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return fail(errno == EWOULDBLOCK ? std::string("another writer has the channel") : errno_text("flock", errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail(errno_text("fstat", errno));
  if (auto wrong = ownership_problem(st)) return fail(*wrong);

  // Empty: ours to set up (new, or created empty by a launcher). Otherwise: a channel to take over,
  // never resized (a reader mapping it would fault on a shrunk object), only checked.
  const bool fresh = st.st_size == 0;
  const std::size_t bytes = fresh ? shm_channel_bytes(kShmSlotCount) : static_cast<std::size_t>(st.st_size);
  if (fresh && ::ftruncate(fd, static_cast<off_t>(bytes)) != 0) return fail(errno_text("ftruncate", errno));
  if (bytes < sizeof(ShmHeader)) return fail(too_small(bytes));
  void* mapping = map(fd, bytes, PROT_READ | PROT_WRITE);
  if (mapping == nullptr) return fail(errno_text("mmap", errno));

  auto* header = static_cast<ShmHeader*>(mapping);
  if (fresh) {
    // The object is zero-filled; placement new starts the atomics' lifetimes in this process.
    header = new (mapping) ShmHeader{};
    header->version = kShmLayoutVersion;
    header->slot_count = kShmSlotCount;
    header->slot_bytes = sizeof(ShmSlot);
    header->width = hal::kImageWidth;
    header->height = hal::kImageHeight;
    header->channels = hal::kImageChannels;
    auto* slots = reinterpret_cast<ShmSlot*>(static_cast<std::uint8_t*>(mapping) + sizeof(ShmHeader));
    for (std::uint32_t i = 0; i < kShmSlotCount; ++i) new (&slots[i]) ShmSlot{};
    // Release, last: a reader that sees the magic sees the fields above.
    header->magic.store(kShmMagic, std::memory_order_release);
  } else if (auto wrong = layout_problem(*header, bytes)) {
    ::munmap(mapping, bytes);
    return fail(*wrong);
  } else if (writer_gone(header->writer_pid)) {
    // Left by a writer that set it up and died (SIGKILL: no destructor unlinked it): ours now,
    // unlinked at our end. A channel a launcher set up (pid 0) stays the launcher's.
    created = true;
  }
  // The writer that owns the name (and unlinks it) is named in the header, for the next one.
  if (created) header->writer_pid = static_cast<std::uint32_t>(::getpid());
  return std::unique_ptr<ShmFrameWriter>(new ShmFrameWriter(channel, fd, mapping, bytes, created));
}

ShmFrameWriter::ShmFrameWriter(std::string name, int fd, void* mapping, std::size_t bytes, bool created) noexcept
    : name_(std::move(name)),
      fd_(fd),
      header_(static_cast<ShmHeader*>(mapping)),
      slots_(reinterpret_cast<ShmSlot*>(static_cast<std::uint8_t*>(mapping) + sizeof(ShmHeader))),
      mapping_bytes_(bytes),
      slot_count_(header_->slot_count),
      created_(created),
      // A taken-over channel continues its numbering: its readers see the next frame as new.
      first_publication_(header_->newest.load(std::memory_order_relaxed) + 1),
      next_publication_(first_publication_) {}

ShmFrameWriter::~ShmFrameWriter() {
  ::munmap(header_, mapping_bytes_);
  ::close(fd_);  // releases the writer lock
  if (created_) ::shm_unlink(name_.c_str());
}

void ShmFrameWriter::publish(const hal::Image& frame) noexcept {
  const std::uint64_t publication = next_publication_++;
  // Slot of publication p: (p - 1) % slot_count. The newest complete slot is that of p - 1, a
  // different one, so readers copying it are not disturbed; a reader is only torn when it is
  // still copying a slot slot_count - 1 publications later.
  ShmSlot& slot = slots_[(publication - 1) % slot_count_];
  const std::int64_t timestamp_ns = frame.timestamp.time_since_epoch().count();
  // Computed before the slot is opened, so the odd window is only the copy.
  const std::uint32_t crc = shm_frame_crc(frame.pixels.data(), frame.sequence, timestamp_ns, publication);

  // Open: an odd seqlock. (v + 1) | 1 is odd even when a writer died here and left v odd.
  const std::uint32_t opened = (slot.seqlock.load(std::memory_order_relaxed) + 1) | 1U;
  slot.seqlock.store(opened, std::memory_order_relaxed);
  // Release fence: orders the odd value before every field store below. A reader that loads any
  // of those fields and then runs its acquire fence is guaranteed to see the seqlock at `opened`
  // or later when it checks again, so a copy mixing two frames is always caught.
  std::atomic_thread_fence(std::memory_order_release);
  slot.crc.store(crc, std::memory_order_relaxed);
  slot.sequence.store(frame.sequence, std::memory_order_relaxed);
  slot.publication.store(publication, std::memory_order_relaxed);
  slot.timestamp_ns.store(timestamp_ns, std::memory_order_relaxed);
  store_pixels(slot, frame.pixels.data(), 0, kShmPixelWords / 2);
  if (mid_write_hook_ != nullptr) mid_write_hook_();
  store_pixels(slot, frame.pixels.data(), kShmPixelWords / 2, kShmPixelWords);
  // Close (release: the fields before the even value), then announce (release: a reader that
  // acquires `newest` finds this slot complete). A writer that dies before this line leaves
  // `newest` at the previous, complete slot.
  slot.seqlock.store(opened + 1, std::memory_order_release);
  header_->newest.store(publication, std::memory_order_release);
}

// ---- Reader -------------------------------------------------------------------------------------

Reader ShmFrameReader::open(std::string_view name, bool* not_yet) {
  if (not_yet != nullptr) *not_yet = false;
  const std::string channel = shm_channel_name(name);
  if (channel.empty()) return Reader::failure(invalid_name(name));
  if (!BusErrorGuard::install()) return Reader::failure(problem(channel, errno_text("sigaction(SIGBUS)", errno)));
  const int fd = ::shm_open(channel.c_str(), O_RDONLY | O_NONBLOCK, 0);  // a planted FIFO must not block
  if (fd < 0) {
    if (not_yet != nullptr) *not_yet = errno == ENOENT;
    return Reader::failure(problem(channel, errno_text("shm_open", errno)));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string what = errno_text("fstat", errno);
    ::close(fd);
    return Reader::failure(problem(channel, what));
  }
  if (auto wrong = ownership_problem(st)) {
    ::close(fd);
    return Reader::failure(problem(channel, *wrong));
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  if (bytes < sizeof(ShmHeader)) {
    ::close(fd);
    if (not_yet != nullptr) *not_yet = bytes == 0;  // created, not yet sized by its writer
    return Reader::failure(problem(channel, too_small(bytes)));
  }
  // Read-only: a reader cannot corrupt the channel for the others.
  const void* mapping = map(fd, bytes, PROT_READ);
  const int map_error = errno;
  ::close(fd);  // the mapping keeps the object
  if (mapping == nullptr) return Reader::failure(problem(channel, errno_text("mmap", map_error)));
  if (auto wrong = layout_problem(*static_cast<const ShmHeader*>(mapping), bytes)) {
    // The magic comes last in a writer's set-up: 0 is a channel being set up.
    if (not_yet != nullptr) *not_yet = static_cast<const ShmHeader*>(mapping)->magic.load(std::memory_order_acquire) == 0;
    ::munmap(const_cast<void*>(mapping), bytes);
    return Reader::failure(problem(channel, *wrong));
  }
  return std::unique_ptr<ShmFrameReader>(new ShmFrameReader(channel, mapping, bytes, st));
}

ShmFrameReader::ShmFrameReader(std::string name, const void* mapping, std::size_t bytes, const struct stat& object) noexcept
    : name_(std::move(name)) {
  attach(mapping, bytes, object);
}

void ShmFrameReader::attach(const void* mapping, std::size_t bytes, const struct stat& object) noexcept {
  header_ = static_cast<const ShmHeader*>(mapping);
  slots_ = reinterpret_cast<const ShmSlot*>(static_cast<const std::uint8_t*>(mapping) + sizeof(ShmHeader));
  mapping_bytes_ = bytes;
  slot_count_ = header_->slot_count;
  device_ = object.st_dev;
  inode_ = object.st_ino;
  last_publication_ = 0;  // a new object numbers its frames from 1
  broken_ = false;
}

ShmFrameReader::~ShmFrameReader() { ::munmap(const_cast<ShmHeader*>(header_), mapping_bytes_); }

base::Status ShmFrameReader::try_read_latest(hal::Image& out) noexcept {
  const base::Status status = broken_ ? base::Status::io_error : guarded_read(out);
  if (status == base::Status::ok) {
    idle_reads_ = 0;
  } else if (++idle_reads_ >= kFollowAfterIdleReads) {
    idle_reads_ = 0;
    (void)follow_name();  // from the next call on, the new object's frames (if it found one)
  }
  return status;
}

bool ShmFrameReader::follow_name() noexcept {
  const int fd = ::shm_open(name_.c_str(), O_RDONLY | O_NONBLOCK, 0);
  if (fd < 0) return false;  // no channel under the name (yet): the writer ended, none took over
  struct stat st {};
  const void* mapping = nullptr;
  std::size_t bytes = 0;
  // Another object than ours (the writer stalled or died: the same one), this user's alone, at
  // least a header; then the same checks as open().
  if (::fstat(fd, &st) == 0 && (st.st_dev != device_ || st.st_ino != inode_) && ownership_fault(st) == OwnershipFault::none &&
      static_cast<std::size_t>(st.st_size) >= sizeof(ShmHeader)) {
    bytes = static_cast<std::size_t>(st.st_size);
    mapping = map(fd, bytes, PROT_READ);
  }
  ::close(fd);
  if (mapping == nullptr) return false;
  if (layout_fault(*static_cast<const ShmHeader*>(mapping), bytes) != LayoutFault::none) {
    ::munmap(const_cast<void*>(mapping), bytes);  // not set up yet, or not a channel: next time
    return false;
  }
  ::munmap(const_cast<ShmHeader*>(header_), mapping_bytes_);
  attach(mapping, bytes, st);
  ++reattachments_;
  return true;
}

base::Status ShmFrameReader::guarded_read(hal::Image& out) noexcept {
  // A writer that shrinks the object under the mapping makes the loads fault (SIGBUS): the guard
  // brings the fault back here, and the channel is broken -- a camera fault every tick, so the
  // frame ages into the failsafe -- until its name names a new channel (follow_name()).
  sigjmp_buf env;
  if (sigsetjmp(env, 0) != 0) {
    broken_ = true;
    ++bus_errors_;
    return base::Status::io_error;
  }
  BusErrorGuard::arm(env, header_, mapping_bytes_);
  const base::Status status = read_newest(out);
  BusErrorGuard::disarm();
  return status;
}

base::Status ShmFrameReader::read_newest(hal::Image& out) noexcept {
  for (int attempt = 0; attempt < kReadAttempts; ++attempt) {
    // Acquire: pairs with the writer's release store, so the slot holds publication `newest` or a
    // later one, never an older one.
    const std::uint64_t newest = header_->newest.load(std::memory_order_acquire);
    if (newest <= last_publication_) return base::Status::empty;
    const ShmSlot& slot = slots_[(newest - 1) % slot_count_];

    // Acquire: the fields written before this (even) value was stored are visible below.
    const std::uint32_t before = slot.seqlock.load(std::memory_order_acquire);
    if ((before & 1U) == 0) {
      const std::uint32_t crc = slot.crc.load(std::memory_order_relaxed);
      const std::uint64_t publication = slot.publication.load(std::memory_order_relaxed);
      const std::int64_t timestamp_ns = slot.timestamp_ns.load(std::memory_order_relaxed);
      copy_.sequence = slot.sequence.load(std::memory_order_relaxed);
      load_pixels(slot, copy_.pixels.data(), 0, kShmPixelWords / 2);
      if (mid_copy_hook_ != nullptr) mid_copy_hook_();
      load_pixels(slot, copy_.pixels.data(), kShmPixelWords / 2, kShmPixelWords);
      // Acquire fence: pairs with the writer's release fence after it opened the slot. If any load
      // above saw a later write, the load below sees that write's odd value or later.
      std::atomic_thread_fence(std::memory_order_acquire);
      if (slot.seqlock.load(std::memory_order_relaxed) == before) {
        // A consistent copy. A wrong CRC here is not a race but a broken writer or memory:
        // retrying would copy the same bytes.
        if (crc != shm_frame_crc(copy_.pixels.data(), copy_.sequence, timestamp_ns, publication)) {
          ++crc_errors_;
          return base::Status::io_error;
        }
        if (publication <= last_publication_) return base::Status::empty;  // cannot happen (see above)
        copy_.timestamp = hal::TimePoint{hal::Duration{timestamp_ns}};
        out = copy_;
        last_publication_ = publication;
        return base::Status::ok;
      }
    }
    // Torn: the writer lapped this reader (slot_count - 1 publications since `newest` was loaded)
    // and is rewriting the slot. The newest slot is another one by now: retry at once.
    ++torn_copies_;
  }
  ++torn_reads_;
  return base::Status::io_error;
}

}  // namespace erm::drivers
