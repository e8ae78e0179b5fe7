// The shared-memory camera channel (issue 19): frames round-trip whole, "no new frame" on a
// re-read, latest wins, headers and names checked at open with one-line errors, one writer at a
// time, torn and corrupt slots never returned, nothing allocated after set-up, a fast writer
// against 100k reads, and a writer killed in the middle of a write. Issue 29: an object shrunk
// under a reader (SIGBUS) is a read error, never a dead reader; a FIFO at the name is refused at
// once; an object another user owns or may write is refused by both ends; a dead writer's
// channel is reclaimed.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <thread>

#include "drivers/camera/shm_frame_channel.hpp"
#include "hal/ports/camera_source.hpp"
#include "hal/types/image.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::Status;
using erm::drivers::ShmFrameReader;
using erm::drivers::ShmFrameWriter;
using erm::drivers::ShmHeader;
using erm::drivers::ShmSlot;
using erm::hal::Image;
using erm::hal::TimePoint;
using namespace std::chrono_literals;

namespace {

// A name per test and process, removed before and after (also when a check fails).
struct ShmName {
  std::string name;
  explicit ShmName(const char* tag) : name("/erm-test-" + std::to_string(::getpid()) + "-" + tag) {
    ::shm_unlink(name.c_str());
  }
  ~ShmName() { ::shm_unlink(name.c_str()); }
  ShmName(const ShmName&) = delete;
  ShmName& operator=(const ShmName&) = delete;
};

bool name_exists(const std::string& name) {
  const int fd = ::shm_open(name.c_str(), O_RDONLY, 0);
  if (fd >= 0) ::close(fd);
  return fd >= 0;
}

// The channel's memory as the test sees it, read-write: to inspect it and to corrupt it on purpose.
// `create_bytes` > 0 creates the object with that size first.
class RawChannel {
 public:
  explicit RawChannel(const std::string& name, std::size_t create_bytes = 0) {
    const int fd = ::shm_open(name.c_str(), O_RDWR | (create_bytes > 0 ? O_CREAT : 0), 0600);
    if (fd < 0) return;
    if (create_bytes > 0 && ::ftruncate(fd, static_cast<off_t>(create_bytes)) != 0) {
      ::close(fd);
      return;
    }
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size > 0) {
      bytes_ = static_cast<std::size_t>(st.st_size);
      void* mapping = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
      mapping_ = mapping == MAP_FAILED ? nullptr : static_cast<std::uint8_t*>(mapping);
    }
    ::close(fd);
  }
  ~RawChannel() {
    if (mapping_ != nullptr) ::munmap(mapping_, bytes_);
  }
  RawChannel(const RawChannel&) = delete;
  RawChannel& operator=(const RawChannel&) = delete;

  bool mapped() const { return mapping_ != nullptr; }
  ShmHeader& header() { return *reinterpret_cast<ShmHeader*>(mapping_); }
  ShmSlot& slot(std::size_t i) { return reinterpret_cast<ShmSlot*>(mapping_ + sizeof(ShmHeader))[i]; }

  // Sets up a valid channel of `slot_count` slots, as a writer would, independently of its code.
  void set_up(std::uint32_t slot_count) {
    auto* header = new (mapping_) ShmHeader{};
    header->version = erm::drivers::kShmLayoutVersion;
    header->slot_count = slot_count;
    header->slot_bytes = sizeof(ShmSlot);
    header->width = 64;
    header->height = 64;
    header->channels = 3;
    header->magic.store(0x4552'4D43);
  }

 private:
  std::uint8_t* mapping_ = nullptr;
  std::size_t bytes_ = 0;
};

// A frame whose pixels, sequence and timestamp all follow from `n`; the timestamp needs 64 bits.
TimePoint time_of(std::uint32_t n) { return TimePoint{1'700'000'000'123'456'789ns + 50ms * static_cast<std::int64_t>(n)}; }

void fill_frame(Image& frame, std::uint32_t n) {
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) frame.pixels[i] = static_cast<std::uint8_t>(i * 31 + n);
  frame.sequence = n;
  frame.timestamp = time_of(n);
}

bool is_frame(const Image& frame, std::uint32_t n) {
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) {
    if (frame.pixels[i] != static_cast<std::uint8_t>(i * 31 + n)) return false;
  }
  return frame.sequence == n && frame.timestamp == time_of(n);
}

using erm::test::opaque;

// The images are 12 KiB each: on the heap, made before any allocation scope.
struct Frames {
  Image published;
  Image read;
};

std::unique_ptr<ShmFrameWriter> make_writer(const std::string& name) {
  auto writer = ShmFrameWriter::create(name);
  INFO(writer.error());
  REQUIRE(writer.ok());
  return std::move(writer).take();
}

std::unique_ptr<ShmFrameReader> make_reader(const std::string& name) {
  auto reader = ShmFrameReader::open(name);
  INFO(reader.error());
  REQUIRE(reader.ok());
  return std::move(reader).take();
}

bool one_line_naming(const std::string& message, const std::string& name) {
  return message.find('\n') == std::string::npos &&
         message.rfind("shared-memory camera '" + name + "': ", 0) == 0;
}

}  // namespace

TEST_CASE("shm channel: a frame round-trips whole, with its sequence and capture time", "[drivers][camera][shm]") {
  ShmName channel("round-trip");
  auto frames = std::make_unique<Frames>();
  // The POSIX name with or without its leading '/'.
  auto writer = make_writer(channel.name.substr(1));
  auto reader = make_reader(channel.name);
  REQUIRE(writer->name() == channel.name);
  REQUIRE(writer->created());
  REQUIRE(reader->slot_count() == erm::drivers::kShmSlotCount);
  erm::hal::CameraSource& camera = *reader;

  fill_frame(frames->published, 7);
  frames->published.at(63, 63, 2) = 0xAB;  // the last value: the whole image crossed
  writer->publish(frames->published);
  fill_frame(frames->published, 8);  // the caller reuses its buffer: the channel holds a copy
  REQUIRE(camera.try_read_latest(frames->read) == Status::ok);
  REQUIRE(frames->read.sequence == 7);
  REQUIRE(frames->read.timestamp == time_of(7));
  REQUIRE(frames->read.at(63, 63, 2) == 0xAB);
  frames->read.at(63, 63, 2) = static_cast<std::uint8_t>(Image::index(63, 63, 2) * 31 + 7);
  REQUIRE(is_frame(frames->read, 7));
  REQUIRE(writer->published() == 1);
}

TEST_CASE("shm channel: a re-read with nothing new is empty and leaves the frame untouched", "[drivers][camera][shm]") {
  ShmName channel("re-read");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);

  fill_frame(frames->read, 200);
  REQUIRE(reader->try_read_latest(frames->read) == Status::empty);  // nothing published yet
  REQUIRE(is_frame(frames->read, 200));

  fill_frame(frames->published, 1);
  writer->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 1));
  fill_frame(frames->read, 201);
  for (int i = 0; i < 3; ++i) {
    REQUIRE(reader->try_read_latest(frames->read) == Status::empty);
    REQUIRE(is_frame(frames->read, 201));
  }

  // "New" is the channel's publication, not the camera's number: a repeated sequence is a frame.
  writer->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 1));
  REQUIRE(reader->try_read_latest(frames->read) == Status::empty);

  // A second reader has its own position: it sees the newest frame once too.
  auto second = make_reader(channel.name);
  REQUIRE(second->try_read_latest(frames->read) == Status::ok);
  REQUIRE(second->try_read_latest(frames->read) == Status::empty);
}

TEST_CASE("shm channel: with many frames published between reads the reader gets the newest", "[drivers][camera][shm]") {
  ShmName channel("newest");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);

  for (std::uint32_t n = 1; n <= 10; ++n) {  // more than the slots: the ring wraps twice
    fill_frame(frames->published, n);
    writer->publish(frames->published);
  }
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 10));
  REQUIRE(reader->try_read_latest(frames->read) == Status::empty);

  for (std::uint32_t n = 11; n <= 13; ++n) {
    fill_frame(frames->published, n);
    writer->publish(frames->published);
  }
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 13));
  REQUIRE(reader->torn_copies() == 0);
  REQUIRE(reader->crc_errors() == 0);
}

TEST_CASE("shm channel: a header that does not match is refused with one line", "[drivers][camera][shm]") {
  ShmName channel("header");
  const std::size_t bytes = erm::drivers::shm_channel_bytes(4);
  RawChannel raw(channel.name, bytes);
  REQUIRE(raw.mapped());
  ShmHeader& header = raw.header();

  // Positive control: the channel as set up here is accepted, so each refusal below is its field's.
  raw.set_up(4);
  REQUIRE(ShmFrameReader::open(channel.name).ok());

  struct Case {
    const char* what;
    void (*corrupt)(ShmHeader&);
    std::string message;  // after "shared-memory camera 'NAME': "
  };
  const Case cases[] = {
      {"magic", [](ShmHeader& h) { h.magic.store(0x1234'5678); }, "not a frame channel (magic 0x12345678, expected 0x45524D43)"},
      {"version", [](ShmHeader& h) { h.version = 9; }, "layout version 9, expected 1"},
      {"geometry", [](ShmHeader& h) { h.width = 32; }, "frames of 32x64x3, expected 64x64x3"},
      {"slot size", [](ShmHeader& h) { h.slot_bytes = 100; }, "slots of 100 bytes, expected " + std::to_string(sizeof(ShmSlot))},
      {"too few slots", [](ShmHeader& h) { h.slot_count = 1; }, "1 slots, expected 2 to 16"},
      {"object size", [](ShmHeader& h) { h.slot_count = 3; },
       std::to_string(bytes) + " bytes, expected " + std::to_string(erm::drivers::shm_channel_bytes(3)) + " for 3 slots"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    raw.set_up(4);
    c.corrupt(header);
    const auto reader = ShmFrameReader::open(channel.name);
    REQUIRE_FALSE(reader.ok());
    REQUIRE(one_line_naming(reader.error(), channel.name));
    REQUIRE(reader.error() == "shared-memory camera '" + channel.name + "': " + c.message);
  }

  // A writer takes over a matching channel it did not create (leaving the name in place when it
  // ends) and refuses a mismatched one without touching it.
  raw.set_up(4);
  {
    auto writer = make_writer(channel.name);
    REQUIRE_FALSE(writer->created());
  }
  REQUIRE(name_exists(channel.name));
  header.version = 9;
  const auto writer = ShmFrameWriter::create(channel.name);
  REQUIRE_FALSE(writer.ok());
  REQUIRE(writer.error() == "shared-memory camera '" + channel.name + "': layout version 9, expected 1");
  REQUIRE(name_exists(channel.name));
  REQUIRE(header.version == 9);
}

TEST_CASE("shm channel: an object too small for a header is refused", "[drivers][camera][shm]") {
  ShmName channel("small");
  RawChannel raw(channel.name, 16);
  REQUIRE(raw.mapped());
  const auto reader = ShmFrameReader::open(channel.name);
  REQUIRE_FALSE(reader.ok());
  REQUIRE(reader.error() == "shared-memory camera '" + channel.name + "': 16 bytes, too small for a frame channel's header (" +
                                std::to_string(sizeof(ShmHeader)) + ")");
  const auto writer = ShmFrameWriter::create(channel.name);
  REQUIRE_FALSE(writer.ok());
  REQUIRE(one_line_naming(writer.error(), channel.name));
}

TEST_CASE("shm channel: a missing or invalid name is a one-line error naming it", "[drivers][camera][shm]") {
  ShmName channel("missing");
  const auto missing = ShmFrameReader::open(channel.name.substr(1));
  REQUIRE_FALSE(missing.ok());
  REQUIRE(missing.error() == "shared-memory camera '" + channel.name + "': shm_open: No such file or directory (errno 2)");

  for (const std::string& bad : {std::string(), std::string("/"), std::string("a/b"), std::string("//x"), std::string(300, 'n')}) {
    INFO(bad);
    const auto reader = ShmFrameReader::open(bad);
    const auto writer = ShmFrameWriter::create(bad);
    REQUIRE_FALSE(reader.ok());
    REQUIRE_FALSE(writer.ok());
    REQUIRE(reader.error().rfind("shared-memory camera '" + bad.substr(0, 20), 0) == 0);  // named (cut after 80)
    REQUIRE(reader.error().find("not a POSIX shared-memory name") != std::string::npos);
    REQUIRE(reader.error().find('\n') == std::string::npos);
    REQUIRE(writer.error() == reader.error());
  }
}

TEST_CASE("shm channel: one writer at a time, and it unlinks only a name it created", "[drivers][camera][shm]") {
  ShmName channel("one-writer");
  {
    auto writer = make_writer(channel.name);
    REQUIRE(writer->created());
    const auto second = ShmFrameWriter::create(channel.name);
    REQUIRE_FALSE(second.ok());
    REQUIRE(second.error() == "shared-memory camera '" + channel.name + "': another writer has the channel");
    REQUIRE(name_exists(channel.name));  // the refused writer did not take the name away
  }
  REQUIRE_FALSE(name_exists(channel.name));  // the creator did

  // A name created empty by someone else (a launcher): the writer sets it up and leaves it.
  REQUIRE(::close(::shm_open(channel.name.c_str(), O_RDWR | O_CREAT, 0600)) == 0);
  {
    auto writer = make_writer(channel.name);
    REQUIRE_FALSE(writer->created());
    auto frames = std::make_unique<Frames>();
    fill_frame(frames->published, 5);
    writer->publish(frames->published);
    auto reader = make_reader(channel.name);
    REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
    REQUIRE(is_frame(frames->read, 5));
  }
  REQUIRE(name_exists(channel.name));
}

TEST_CASE("shm channel: a torn slot is retried then reported, a corrupt one reported, neither returned", "[drivers][camera][shm]") {
  ShmName channel("torn");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);
  RawChannel raw(channel.name);
  REQUIRE(raw.mapped());

  fill_frame(frames->published, 1);
  writer->publish(frames->published);  // publication 1: slot 0
  ShmSlot& slot = raw.slot(0);
  const std::uint32_t closed = slot.seqlock.load();
  REQUIRE(closed % 2 == 0);

  // The newest slot held open, as by a writer in the middle of it: every attempt is torn.
  slot.seqlock.store(closed + 1);
  fill_frame(frames->read, 200);
  REQUIRE(reader->try_read_latest(frames->read) == Status::io_error);
  REQUIRE(is_frame(frames->read, 200));
  REQUIRE(reader->torn_reads() == 1);
  REQUIRE(reader->torn_copies() == ShmFrameReader::kReadAttempts);
  slot.seqlock.store(closed);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);  // the next call tries again
  REQUIRE(is_frame(frames->read, 1));

  // A consistent slot whose contents do not match its CRC: one pixel, then the timestamp.
  fill_frame(frames->published, 2);
  writer->publish(frames->published);  // publication 2: slot 1
  ShmSlot& second = raw.slot(1);
  second.pixels[100].store(second.pixels[100].load() ^ 0x0100);
  fill_frame(frames->read, 201);
  REQUIRE(reader->try_read_latest(frames->read) == Status::io_error);
  REQUIRE(is_frame(frames->read, 201));
  REQUIRE(reader->crc_errors() == 1);
  second.pixels[100].store(second.pixels[100].load() ^ 0x0100);
  second.timestamp_ns.store(second.timestamp_ns.load() + 1);
  REQUIRE(reader->try_read_latest(frames->read) == Status::io_error);
  REQUIRE(reader->crc_errors() == 2);
  second.timestamp_ns.store(second.timestamp_ns.load() - 1);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 2));
  REQUIRE(reader->torn_reads() == 1);
}

TEST_CASE("shm channel: publishing and reading allocate nothing after set-up", "[drivers][camera][shm][alloc]") {
  ShmName channel("alloc");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);
  fill_frame(frames->published, 0);

  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    writer->publish(frames->published);
    delete static_cast<int*>(opaque(new int(1)));
    (void)reader->try_read_latest(frames->read);
    REQUIRE(control.allocations() >= 1);
  }

  std::uint32_t mismatches = 0;
  erm::test::AllocationScope scope;
  for (std::uint32_t n = 1; n <= 2'000; ++n) {
    frames->published.sequence = n;
    writer->publish(frames->published);
    if (n % 2 == 0) writer->publish(frames->published);  // a frame never read every other time
    if (reader->try_read_latest(frames->read) != Status::ok || frames->read.sequence != n) ++mismatches;
    if (reader->try_read_latest(frames->read) != Status::empty) ++mismatches;
  }
  const std::uint64_t allocations = scope.allocations();

  REQUIRE(allocations == 0);
  REQUIRE(mismatches == 0);
  REQUIRE(writer->published() == 1 + 2'000 + 1'000);
}

TEST_CASE("shm channel: a reader follows its name to a new writer's channel, allocating nothing", "[drivers][camera][shm][alloc]") {
  constexpr std::uint32_t kFollow = ShmFrameReader::kFollowAfterIdleReads;
  ShmName channel("follow");
  auto frames = std::make_unique<Frames>();
  auto first = make_writer(channel.name);
  auto reader = make_reader(channel.name);
  fill_frame(frames->published, 1);
  first->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  // The camera process ends cleanly (its name unlinked) and a new one sets the name up again:
  // the reader still maps the old object, which never gets another frame.
  first.reset();
  REQUIRE_FALSE(name_exists(channel.name));
  auto second = make_writer(channel.name);
  REQUIRE(second->created());
  fill_frame(frames->published, 2);
  second->publish(frames->published);

  {  // positive control: the counter sees an allocation made between the same calls
    erm::test::AllocationScope control;
    delete static_cast<int*>(opaque(new int(1)));
    (void)reader->try_read_latest(frames->read);
    REQUIRE(control.allocations() >= 1);
  }
  erm::test::AllocationScope scope;
  std::uint32_t empty = 1;  // the control's call
  while (empty < kFollow - 1 && reader->try_read_latest(frames->read) == Status::empty) ++empty;
  const std::uint64_t before = reader->reattachments();  // kFollow - 1 calls without a frame: not yet
  const Status at_follow = reader->try_read_latest(frames->read);
  const Status after = reader->try_read_latest(frames->read);
  const std::uint64_t allocations = scope.allocations();

  REQUIRE(empty == kFollow - 1);
  REQUIRE(before == 0);
  REQUIRE(at_follow == Status::empty);  // the kFollow-th call without a frame maps the new channel
  REQUIRE(reader->reattachments() == 1);
  REQUIRE(after == Status::ok);
  REQUIRE(is_frame(frames->read, 2));
  REQUIRE(allocations == 0);
}

TEST_CASE("shm channel: a stalled writer's channel is kept; a new one anyone may write is not followed", "[drivers][camera][shm]") {
  constexpr std::uint32_t kFollow = ShmFrameReader::kFollowAfterIdleReads;
  ShmName channel("stalled");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);
  fill_frame(frames->published, 1);
  writer->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  for (std::uint32_t i = 0; i < 3 * kFollow; ++i) REQUIRE(reader->try_read_latest(frames->read) == Status::empty);
  REQUIRE(reader->reattachments() == 0);  // the name still names its object
  fill_frame(frames->published, 2);
  writer->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 2));

  writer.reset();
  auto planted = make_writer(channel.name);
  REQUIRE(::chmod(("/dev/shm" + channel.name).c_str(), 0666) == 0);
  fill_frame(frames->published, 3);
  planted->publish(frames->published);
  for (std::uint32_t i = 0; i < 3 * kFollow; ++i) REQUIRE(reader->try_read_latest(frames->read) == Status::empty);
  REQUIRE(reader->reattachments() == 0);
  REQUIRE(is_frame(frames->read, 2));
}

namespace {

// A preempted reader, forced: every 4th copy stops half-way until the writer has published
// slot_count more frames (at most 100 ms), so that it has rewritten the slot under the copy.
struct Preemption {
  static inline std::atomic<const ShmHeader*> header{nullptr};
  static inline std::uint64_t copies = 0;       // the reader thread's only
  static inline std::uint64_t overwritten = 0;  // copies the writer certainly tore

  static void hook() noexcept {
    if (++copies % 4 != 0) return;
    const ShmHeader* h = header.load();
    // The slot being copied holds a publication p <= newest; among the next slot_count
    // publications one is p + k * slot_count, written into this very slot.
    const std::uint64_t target = h->newest.load() + h->slot_count;
    const auto deadline = std::chrono::steady_clock::now() + 100ms;
    while (h->newest.load() < target && std::chrono::steady_clock::now() < deadline) {
    }
    if (h->newest.load() >= target) ++overwritten;
  }
};

// The race: a thread publishes as fast as it can while this one calls the reader, each call
// followed by a busy pause of 2 us (so that the calls span many frames). Counted here,
// checked by the caller after the join (Catch2's checks are not thread-safe).
struct RaceResult {
  std::uint64_t frames = 0, empty = 0, failed = 0, wrong = 0, out_of_order = 0, other = 0;
  std::uint64_t published = 0, torn_copies = 0, torn_reads = 0, crc_errors = 0, overwritten = 0;
};

RaceResult race(ShmFrameWriter& writer, ShmFrameReader& reader, const ShmHeader& header) {
  Preemption::header = &header;
  Preemption::copies = Preemption::overwritten = 0;
  reader.set_mid_copy_hook_for_test(&Preemption::hook);
  auto read = std::make_unique<Image>();
  std::atomic<bool> stop{false};
  std::thread writer_thread([&] {
    auto frame = std::make_unique<Image>();
    for (std::uint32_t n = 1; !stop.load(std::memory_order_relaxed); ++n) {
      fill_frame(*frame, n);
      writer.publish(*frame);
    }
  });

  RaceResult r;
  std::uint32_t last = 0;
  // 100k calls, and on (for at most a minute) until 20 copies were torn for certain: on a loaded
  // machine the two threads may share one core and take turns for long stretches.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  for (int i = 0; i < 100'000 || (Preemption::overwritten < 20 && std::chrono::steady_clock::now() < deadline); ++i) {
    switch (reader.try_read_latest(*read)) {
      case Status::ok:
        ++r.frames;
        if (!is_frame(*read, read->sequence)) ++r.wrong;  // pixels and time of one frame
        if (read->sequence <= last) ++r.out_of_order;
        last = read->sequence;
        break;
      case Status::empty: ++r.empty; break;
      case Status::io_error: ++r.failed; break;
      default: ++r.other; break;
    }
    for (const auto until = std::chrono::steady_clock::now() + 2us; std::chrono::steady_clock::now() < until;) {
    }
  }
  stop.store(true);
  writer_thread.join();
  reader.set_mid_copy_hook_for_test(nullptr);
  r.published = writer.published();
  r.torn_copies = reader.torn_copies();
  r.torn_reads = reader.torn_reads();
  r.crc_errors = reader.crc_errors();
  r.overwritten = Preemption::overwritten;
  return r;
}

}  // namespace

TEST_CASE("shm channel: a writer as fast as it can against 100k reads: only whole frames, in order", "[drivers][camera][shm][threads]") {
  ShmName channel("concurrent");
  std::uint32_t slots = 0;
  SECTION("the writer's four slots") { slots = 4; }
  SECTION("two slots, the fewest: the writer laps a reader after one frame") { slots = 2; }
  RawChannel raw(channel.name, erm::drivers::shm_channel_bytes(slots));
  REQUIRE(raw.mapped());
  raw.set_up(slots);
  auto writer = make_writer(channel.name);  // takes the channel over
  auto reader = make_reader(channel.name);
  REQUIRE(reader->slot_count() == slots);

  const RaceResult r = race(*writer, *reader, raw.header());
  INFO("slots " << slots << ": frames " << r.frames << ", empty " << r.empty << ", torn copies " << r.torn_copies
                << " (" << r.overwritten << " forced), torn reads " << r.torn_reads << ", published " << r.published);
  REQUIRE(r.wrong == 0);
  REQUIRE(r.out_of_order == 0);
  REQUIRE(r.other == 0);
  REQUIRE(r.crc_errors == 0);  // the seqlock caught every torn copy: the CRC had nothing left to catch
  REQUIRE(r.failed == r.torn_reads);
  REQUIRE(r.frames + r.empty + r.failed >= 100'000);
  REQUIRE(r.frames > 0);
  REQUIRE(r.overwritten >= 20);             // torn copies were made for certain ...
  REQUIRE(r.torn_copies >= r.overwritten);  // ... and every one was caught
}

TEST_CASE("shm channel: a writer killed mid-write leaves the previous frame, never the torn one", "[drivers][camera][shm][fork]") {
  ShmName channel("killed");
  auto frames = std::make_unique<Frames>();
  int ready[2];
  int go[2];
  REQUIRE(::pipe(ready) == 0);
  REQUIRE(::pipe(go) == 0);

  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // the writer process: frame 1 whole, frame 2 killed half-way
    ::close(ready[0]);
    ::close(go[1]);
    auto created = ShmFrameWriter::create(channel.name);
    if (!created.ok()) ::_exit(2);
    ShmFrameWriter& writer = *created.value();
    fill_frame(frames->published, 1);
    writer.publish(frames->published);
    char c = 'r';
    if (::write(ready[1], &c, 1) != 1 || ::read(go[0], &c, 1) != 1) ::_exit(3);
    writer.set_mid_write_hook_for_test([]() noexcept { ::raise(SIGKILL); });
    fill_frame(frames->published, 2);
    writer.publish(frames->published);
    ::_exit(4);  // not reached: the hook killed the writer
  }

  ::close(ready[1]);
  ::close(go[0]);
  char c = 0;
  const bool child_ready = ::read(ready[0], &c, 1) == 1;
  auto reader = ShmFrameReader::open(channel.name);  // opened while the writer lives
  c = 'g';
  const bool told = ::write(go[1], &c, 1) == 1;
  ::close(ready[0]);
  ::close(go[1]);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(child_ready);
  REQUIRE(told);
  INFO(reader.error());
  REQUIRE(reader.ok());
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(WTERMSIG(status) == SIGKILL);

  // The child really died mid-write: publication 2's slot is open and half-written, and the
  // newest complete publication is still 1.
  RawChannel raw(channel.name);
  REQUIRE(raw.mapped());
  REQUIRE(raw.header().newest.load() == 1);
  REQUIRE(raw.slot(1).seqlock.load() % 2 == 1);
  REQUIRE(raw.slot(1).publication.load() == 2);

  // The reader: the previous good frame once, then no new frame, for as long as nobody writes.
  ShmFrameReader& camera = *reader.value();
  REQUIRE(camera.try_read_latest(frames->read) == Status::ok);
  REQUIRE(is_frame(frames->read, 1));
  fill_frame(frames->read, 200);
  for (int i = 0; i < 10; ++i) REQUIRE(camera.try_read_latest(frames->read) == Status::empty);
  REQUIRE(is_frame(frames->read, 200));
  REQUIRE(camera.torn_copies() == 0);

  // A new writer takes the channel over (the dead one's lock is gone with it), writes into the
  // slot left open, and the same reader goes on. The dead writer had set the channel up, so the
  // new one reclaims it: it unlinks the name at its end (nothing left behind for good).
  REQUIRE(raw.header().writer_pid == static_cast<std::uint32_t>(child));
  {
    auto next = make_writer(channel.name);
    REQUIRE(next->created());
    REQUIRE(raw.header().writer_pid == static_cast<std::uint32_t>(::getpid()));
    fill_frame(frames->published, 3);
    next->publish(frames->published);
    REQUIRE(raw.slot(1).seqlock.load() % 2 == 0);
    REQUIRE(camera.try_read_latest(frames->read) == Status::ok);
    REQUIRE(is_frame(frames->read, 3));
    REQUIRE(camera.try_read_latest(frames->read) == Status::empty);
  }
  REQUIRE_FALSE(name_exists(channel.name));  // reclaimed: the writer that took over unlinked it
  REQUIRE(camera.torn_reads() == 0);
  REQUIRE(camera.crc_errors() == 0);
}

TEST_CASE("shm channel: an object shrunk under the reader is a read error for good, not SIGBUS", "[drivers][camera][shm][fork]") {
  ShmName channel("shrunk");
  auto frames = std::make_unique<Frames>();
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);
  fill_frame(frames->published, 1);
  writer->publish(frames->published);
  REQUIRE(reader->try_read_latest(frames->read) == Status::ok);
  // Another process (as `truncate -s 64 /dev/shm/NAME` would) shrinks the object to its header
  // and announces a new frame there: the reader's mapping of the slots now reaches past its end.
  const int fd = ::shm_open(channel.name.c_str(), O_RDWR, 0);
  REQUIRE(fd >= 0);
  REQUIRE(::ftruncate(fd, 64) == 0);
  void* page = ::mmap(nullptr, 64, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  REQUIRE(page != MAP_FAILED);
  static_cast<ShmHeader*>(page)->newest.store(2);
  ::munmap(page, 64);
  ::close(fd);
  // In a child, so that a SIGBUS the guard misses kills the child, not the test: the reader's
  // next reads fail, counted once, the frame it holds untouched.
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    fill_frame(frames->read, 7);
    const bool failed = reader->try_read_latest(frames->read) == Status::io_error &&
                        reader->try_read_latest(frames->read) == Status::io_error;
    const bool counted = reader->bus_errors() == 1 && is_frame(frames->read, 7);
    // Broken until the name names a new channel: then the reader follows it.
    ::shm_unlink(channel.name.c_str());
    auto next = ShmFrameWriter::create(channel.name);
    if (!next.ok()) ::_exit(2);
    fill_frame(frames->published, 9);
    next.value()->publish(frames->published);
    bool followed = false;
    for (std::uint32_t i = 0; i <= ShmFrameReader::kFollowAfterIdleReads && !followed; ++i)
      followed = reader->try_read_latest(frames->read) == Status::ok;
    ::_exit(failed && counted && followed && is_frame(frames->read, 9) && reader->bus_errors() == 1 ? 0 : 1);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CAPTURE(WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
}

TEST_CASE("shm channel: a SIGBUS outside a guarded read still kills, as without the guard", "[drivers][camera][shm][fork]") {
  ShmName channel("unguarded");
  auto writer = make_writer(channel.name);
  auto reader = make_reader(channel.name);  // installs the guard's handler
  constexpr int kSurvived = 3;
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::raise(SIGBUS);
    ::_exit(kSurvived);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CAPTURE(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  REQUIRE_FALSE((WIFEXITED(status) && WEXITSTATUS(status) == kSurvived));
#if defined(__SANITIZE_ADDRESS__)
  // The disposition before the guard was AddressSanitizer's handler: it reports and exits non-zero.
  REQUIRE(WIFEXITED(status));
#else
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(WTERMSIG(status) == SIGBUS);
#endif
}

TEST_CASE("shm channel: a FIFO at the name is refused at once by both ends", "[drivers][camera][shm][fork]") {
  ShmName channel("fifo");
  const std::string path = "/dev/shm" + channel.name;
  REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
  const pid_t child = ::fork();  // a blocking open would hang: the child has 5 s
  REQUIRE(child >= 0);
  if (child == 0) {
    ::alarm(5);
    const auto reader = ShmFrameReader::open(channel.name);
    const auto writer = ShmFrameWriter::create(channel.name);
    const bool refused = !reader.ok() && reader.error().find("not a shared-memory object") != std::string::npos && !writer.ok() &&
                         writer.error().find("not a shared-memory object") != std::string::npos;
    ::_exit(refused ? 0 : 1);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  ::unlink(path.c_str());
  CAPTURE(WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
}

TEST_CASE("shm channel: created 0600; an object anyone may write, or another user's, is refused by both ends", "[drivers][camera][shm]") {
  ShmName channel("mode");
  {
    auto writer = make_writer(channel.name);
    struct stat st {};
    REQUIRE(::stat(("/dev/shm" + channel.name).c_str(), &st) == 0);
    REQUIRE((st.st_mode & 0777) == 0600);
    // Made world-writable under a running channel: a new reader refuses it.
    REQUIRE(::chmod(("/dev/shm" + channel.name).c_str(), 0666) == 0);
    const auto reader = ShmFrameReader::open(channel.name);
    REQUIRE_FALSE(reader.ok());
    REQUIRE(reader.error() == "shared-memory camera '" + channel.name + "': mode 0666: writable by its group or by anyone");
  }
  // Someone else's object, world-writable, at the name: the writer does not take it over.
  const int fd = ::shm_open(channel.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
  REQUIRE(fd >= 0);
  REQUIRE(::fchmod(fd, 0666) == 0);
  const auto writer = ShmFrameWriter::create(channel.name);
  REQUIRE_FALSE(writer.ok());
  REQUIRE(writer.error().find("mode 0666") != std::string::npos);
  // Another user's (as root only: chown needs the privilege).
  if (::geteuid() == 0) {
    REQUIRE(::fchmod(fd, 0600) == 0);
    REQUIRE(::fchown(fd, 65534, 65534) == 0);
    const auto foreign = ShmFrameWriter::create(channel.name);
    REQUIRE_FALSE(foreign.ok());
    REQUIRE(foreign.error().find("owned by uid 65534") != std::string::npos);
    const auto foreign_reader = ShmFrameReader::open(channel.name);
    REQUIRE_FALSE(foreign_reader.ok());
    REQUIRE(foreign_reader.error().find("owned by uid 65534") != std::string::npos);
  } else {
    WARN("not root: the foreign-owner case needs chown");
  }
  ::close(fd);
}
