// libFuzzer target for the shared-memory camera channel's reader (drivers/camera/
// shm_frame_channel.hpp): erm-ecu maps an object in /dev/shm that another process wrote, so its
// bytes are outside data. ShmFrameReader::open checks the header (magic, layout version, frame
// geometry, slot size and count, object size) and try_read_latest trusts only what passes the
// seqlock and the CRC; ShmFrameWriter::create takes over a channel it finds with the same check.
// Whatever the object's bytes and size, none of them may crash, read outside the mapping, hit
// undefined behaviour or leak. open() fails with one line naming the channel, and says "not yet"
// only for an object whose magic is still 0 (a channel being set up; an empty object cannot be
// made here with a header). A reader that opened returns ok only for a slot whose CRC matches,
// with that slot's pixels and sequence, and then empty until something newer is published. The
// writer takes over exactly the channels the reader accepts, and a frame it publishes reads back
// whole through a new reader.
//
// The object is created per run with shm_open under a name of this process's own
// ("/erm-fuzz-<pid>-cam", O_EXCL, mode 0600) and removed after the run. The input:
//   byte 0   bit 0: write a valid header's fixed fields (magic, version, geometry, slot size)
//            over the input's, so that the rest of the check and the slots are reached;
//            bit 1: the object's size is the channel size for the header's slot count (when it
//            is 2..16), else it is the next u32 mod (the 16-slot size + 128) (at least 64);
//            bit 2: reseal the newest slot (its CRC computed over its own fields and pixels);
//            bit 3: take the channel over with a writer and publish a frame.
//   then     [u32 size selector, when bit 1 is clear], the object's bytes from offset 0 (the
//            64-byte header, then the slots), zero after the input's end.
// Seeds (corpus_shm_camera/): a channel as ShmFrameWriter sets it up (empty, one frame, a frame
// mid-write), and one header per check.

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "drivers/camera/shm_frame_channel.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace erm;
using namespace erm::drivers;

constexpr std::size_t kMaxBytes = shm_channel_bytes(kShmMaxSlotCount) + 128;

// The object's bytes: what the input gives (and the fixes below), zeros after it -- as the
// object is after ftruncate, so only this prefix is written (a channel is 50 to 200 KB).
class Image {
 public:
  explicit Image(std::size_t object_bytes) : object_bytes_(object_bytes) {}
  std::vector<std::uint8_t>& prefix() { return prefix_; }
  const std::vector<std::uint8_t>& prefix() const { return prefix_; }
  std::size_t size() const { return object_bytes_; }
  std::uint8_t at(std::size_t i) const { return i < prefix_.size() ? prefix_[i] : 0; }
  template <class T>
  T load(std::size_t at_byte) const {
    std::uint8_t raw[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) raw[i] = at(at_byte + i);
    T v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }
  template <class T>
  void store(std::size_t at_byte, T v) {
    if (at_byte + sizeof v > object_bytes_) return;
    if (prefix_.size() < at_byte + sizeof v) prefix_.resize(at_byte + sizeof v, 0);
    std::memcpy(prefix_.data() + at_byte, &v, sizeof v);
  }
  void copy(std::size_t from, std::size_t n, std::uint8_t* out) const {
    for (std::size_t i = 0; i < n; ++i) out[i] = at(from + i);
  }

 private:
  std::size_t object_bytes_;
  std::vector<std::uint8_t> prefix_;
};

// Field offsets: the layout is the header's (native byte order, one host).
constexpr std::size_t kMagicAt = offsetof(ShmHeader, magic), kVersionAt = offsetof(ShmHeader, version),
                      kSlotCountAt = offsetof(ShmHeader, slot_count), kSlotBytesAt = offsetof(ShmHeader, slot_bytes),
                      kWidthAt = offsetof(ShmHeader, width), kHeightAt = offsetof(ShmHeader, height),
                      kChannelsAt = offsetof(ShmHeader, channels), kNewestAt = offsetof(ShmHeader, newest);
constexpr std::size_t kCrcAt = offsetof(ShmSlot, crc), kSequenceAt = offsetof(ShmSlot, sequence),
                      kPublicationAt = offsetof(ShmSlot, publication), kTimestampAt = offsetof(ShmSlot, timestamp_ns),
                      kPixelsAt = offsetof(ShmSlot, pixels), kSeqlockAt = offsetof(ShmSlot, seqlock);

// The object, created for one run and removed after it.
class Object {
 public:
  explicit Object(const Image& image) : name_("/erm-fuzz-" + std::to_string(::getpid()) + "-cam") {
    const std::vector<std::uint8_t>& bytes = image.prefix();
    ::shm_unlink(name_.c_str());  // a previous run that crashed
    const int fd = ::shm_open(name_.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    if (fd < 0) fuzz::fail("shm_open", name_);
    if (::fchmod(fd, 0600) != 0 || ::ftruncate(fd, static_cast<off_t>(image.size())) != 0) fuzz::fail("ftruncate", name_);
    for (std::size_t done = 0; done < bytes.size();) {
      const ssize_t n = ::pwrite(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
      if (n <= 0) fuzz::fail("pwrite", name_);
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
  }
  ~Object() { ::shm_unlink(name_.c_str()); }
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

void check_problem(const std::string& e, const std::string& name) {
  if (e.find('\n') != std::string::npos) fuzz::fail("a problem that is not one line", e);
  if (e.find("'" + name + "'") == std::string::npos) fuzz::fail("a problem that does not name the channel", e);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const std::uint8_t mode = in.u8();
  const std::uint32_t selector = (mode & 2) == 0 ? in.u32() : 0;
  std::uint8_t header[sizeof(ShmHeader)];
  fuzz::Bytes(in.data(), in.size()).copy(header, sizeof header);
  std::uint32_t slot_count;
  std::memcpy(&slot_count, header + kSlotCountAt, sizeof slot_count);
  const bool count_ok = slot_count >= 2 && slot_count <= kShmMaxSlotCount;
  const std::size_t object_bytes = (mode & 2) != 0 && count_ok ? shm_channel_bytes(slot_count)
                                                               : std::max<std::size_t>(sizeof(ShmHeader), selector % kMaxBytes);
  Image bytes(object_bytes);
  bytes.prefix().assign(in.data(), in.data() + std::min(in.size(), object_bytes));
  if ((mode & 1) != 0) {
    bytes.store(kMagicAt, kShmMagic);
    bytes.store(kVersionAt, kShmLayoutVersion);
    bytes.store(kSlotBytesAt, static_cast<std::uint32_t>(sizeof(ShmSlot)));
    bytes.store(kWidthAt, static_cast<std::uint32_t>(hal::kImageWidth));
    bytes.store(kHeightAt, static_cast<std::uint32_t>(hal::kImageHeight));
    bytes.store(kChannelsAt, static_cast<std::uint32_t>(hal::kImageChannels));
  }

  // The newest slot, if the object holds it.
  const auto newest = bytes.load<std::uint64_t>(kNewestAt);
  std::size_t slot_at = 0;
  if (count_ok && newest != 0) {
    const std::size_t at = sizeof(ShmHeader) + static_cast<std::size_t>((newest - 1) % slot_count) * sizeof(ShmSlot);
    if (at + sizeof(ShmSlot) <= object_bytes) slot_at = at;
  }
  static std::uint8_t pixels[hal::kImageValues];
  if (slot_at != 0) bytes.copy(slot_at + kPixelsAt, sizeof pixels, pixels);
  if ((mode & 4) != 0 && slot_at != 0) {
    bytes.store(slot_at + kCrcAt, shm_frame_crc(pixels, bytes.load<std::uint32_t>(slot_at + kSequenceAt),
                                                bytes.load<std::int64_t>(slot_at + kTimestampAt),
                                                bytes.load<std::uint64_t>(slot_at + kPublicationAt)));
  }
  const Object object(bytes);

  bool not_yet = true;
  auto opened = ShmFrameReader::open(object.name(), &not_yet);
  if (!opened.ok()) {
    check_problem(opened.error(), object.name());
    if (not_yet) ERM_FUZZ_CHECK(bytes.load<std::uint32_t>(kMagicAt) == 0);
  } else {
    ERM_FUZZ_CHECK(!not_yet && count_ok && object_bytes == shm_channel_bytes(slot_count));
    ShmFrameReader& reader = *opened.value();
    ERM_FUZZ_CHECK(reader.slot_count() == slot_count && reader.name() == object.name());
    hal::Image frame;
    frame.sequence = 0xDEADBEEF;
    const base::Status first = reader.try_read_latest(frame);
    ERM_FUZZ_CHECK(first == base::Status::ok || first == base::Status::empty || first == base::Status::io_error);
    if (newest == 0) ERM_FUZZ_CHECK(first == base::Status::empty);
    if (first != base::Status::ok) ERM_FUZZ_CHECK(frame.sequence == 0xDEADBEEF);  // untouched
    if (first == base::Status::ok) {
      ERM_FUZZ_CHECK(slot_at != 0 && (bytes.load<std::uint32_t>(slot_at + kSeqlockAt) & 1U) == 0);
      ERM_FUZZ_CHECK(frame.sequence == bytes.load<std::uint32_t>(slot_at + kSequenceAt));
      ERM_FUZZ_CHECK(std::memcmp(frame.pixels.data(), pixels, hal::kImageValues) == 0);
      ERM_FUZZ_CHECK(frame.timestamp.time_since_epoch().count() == bytes.load<std::int64_t>(slot_at + kTimestampAt));
      ERM_FUZZ_CHECK(reader.try_read_latest(frame) == base::Status::empty);  // nothing newer was published
    }
    ERM_FUZZ_CHECK(reader.bus_errors() == 0);
  }

  if ((mode & 8) != 0) {
    // The writer's check is the reader's (plus the lock): it takes over what the reader opens.
    auto writer = ShmFrameWriter::create(object.name());
    ERM_FUZZ_CHECK(writer.ok() == opened.ok());
    if (!writer.ok()) {
      check_problem(writer.error(), object.name());
    } else if (newest < (1ULL << 62)) {
      hal::Image frame;
      for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = static_cast<std::uint8_t>(i * 7 + mode);
      frame.sequence = 77;
      frame.timestamp = hal::TimePoint{hal::Duration{1'000'000}};
      writer.value()->publish(frame);
      auto fresh = ShmFrameReader::open(object.name());
      ERM_FUZZ_CHECK(fresh.ok());
      hal::Image got;
      ERM_FUZZ_CHECK(fresh.value()->try_read_latest(got) == base::Status::ok);
      ERM_FUZZ_CHECK(got.pixels == frame.pixels && got.sequence == frame.sequence && got.timestamp == frame.timestamp);
    }
  }
  return 0;
}
