#pragma once
// The bus as candump records it (`candump -L`, read by canplayer, python-can and canmatrix):
//   (1712345678.123456) vcan0 120#00800080057A0C4F
// one line per frame: the time in seconds with microseconds, the interface, the ID in hex (3
// digits standard, 8 extended), '#', the data in hex; CAN FD as ID##F then the data, F the flags
// nibble (1: bit-rate switch).
//
// LoggedCanPort sits between a node and its port and records every frame that the node sent
// (stamped with the clock's time at the send) or received (stamped with its receive time). The
// node's tick never writes: a record is a copy into a fixed queue, and a writer thread drains it
// to the file every few milliseconds, so a slow disk costs lines (counted, never the tick). In
// lockstep the times are the simulation's, so two runs of one scenario log the same lines.
//
// The file is written as the host tools' outputs are: to "NAME.partial" beside it (created
// exclusively, never through a symbolic link; an existing one, kept from a killed run, is left
// and the next free "NAME.partial.K" taken), every write checked, and renamed over NAME by
// finish() -- so a good log is never destroyed by a failed run, a killed run leaves what it wrote
// in the .partial, and a full disk is an error naming the log, not a cut line and exit 0. A
// target that exists and is not a regular file (/dev/null, a FIFO) is written in place.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hal/base/expected.hpp"
#include "hal/ports/can_port.hpp"
#include "hal/ports/clock.hpp"
#include "hal/types/can_frame.hpp"

namespace erm::drivers {

// The longest line: "(sssssssssss.uuuuuu) " + an interface name (15) + " 12345678##1" + 64 bytes in hex.
inline constexpr std::size_t kCandumpLineMax = 24 + 15 + 12 + 2 * hal::kMaxFdLength + 1;

// One candump log line for `frame` at `time` into `out` (NUL-terminated, no newline; a longer
// interface name is cut); returns its length. No allocation. Frames that are not hal::is_valid
// are written as their fields say.
std::size_t format_candump_line(char (&out)[kCandumpLineMax], hal::TimePoint time, std::string_view interface,
                                const hal::CanFrame& frame) noexcept;

class CandumpLog {
 public:
  static constexpr std::size_t kQueueFrames = 4096;  // 204 s of our four frames per 50 ms tick

  // "" when `path` can be a log: not a directory, in a directory this process may write. For a
  // check of the arguments before anything is opened; open() says the same.
  static std::string check_path(const std::string& path);

  // Creates the temporary file and starts the writer. Error, one line:
  // "--log 'x/y.log': No such file or directory".
  static base::Expected<std::unique_ptr<CandumpLog>> open(const std::string& path, std::string interface);

  // Stops the writer after it has written everything queued, closes the file and renames it into
  // place. "" when every recorded line is in the log; else one line naming the log, the lines
  // written and the reason ("--log 'x.log': write failed after 312 lines: No space left on
  // device"; the partial file is then removed and an old log at the name is untouched). Once.
  [[nodiscard]] std::string finish();

  // finish() if it was not called (its problem then goes unreported).
  ~CandumpLog();
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;

  // From the one thread that owns the port: a copy into the queue, lock-free, never blocks.
  void record(hal::TimePoint time, const hal::CanFrame& frame) noexcept;

  std::uint64_t recorded() const noexcept { return head_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_; }  // queue full: the writer fell behind
  // Lines in the file, and lines recorded but not written because a write failed.
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_acquire); }
  std::uint64_t unwritten() const noexcept { return unwritten_.load(std::memory_order_acquire); }
  const std::string& path() const noexcept { return path_; }

 private:
  struct Entry {
    hal::TimePoint time{};
    hal::CanFrame frame{};
  };
  CandumpLog(int fd, std::string path, std::string temporary, std::string interface);
  void write_loop();
  void drain();                                         // writes what is queued
  bool write_all(const char* data, std::size_t bytes);  // false (error_ set) when a write failed

  int fd_;
  std::string path_;
  std::string temporary_;  // empty: written in place
  bool finished_ = false;
  int error_ = 0;  // the first write's errno (the writer thread's until it is joined)
  std::atomic<std::uint64_t> written_{0}, unwritten_{0};
  std::string interface_;
  std::vector<Entry> queue_;            // kQueueFrames, a single-producer single-consumer ring
  std::atomic<std::uint64_t> head_{0};  // entries recorded (the producer's)
  std::atomic<std::uint64_t> tail_{0};  // entries written (the writer's)
  std::uint64_t dropped_ = 0;           // the producer's
  std::atomic<bool> stop_{false};
  std::thread writer_;
};

// How a received frame's line is stamped: its receive time (the driver's), or the clock's time
// when the node takes it -- for a simulator in lockstep, whose clock is the simulation's while
// the socket stamps the host's.
enum class ReceiveStamp : std::uint8_t { receive_time,
                                         clock };

// hal::CanPort that records into `log` what passes through `inner`. `clock` stamps the sends.
class LoggedCanPort final : public hal::CanPort {
 public:
  LoggedCanPort(hal::CanPort& inner, const hal::Clock& clock, CandumpLog& log,
                ReceiveStamp receives = ReceiveStamp::receive_time) noexcept
      : inner_(inner), clock_(clock), log_(log), receives_(receives) {}
  base::Status try_send(const hal::CanFrame& frame) noexcept override;
  base::Status try_receive(hal::CanFrame& out) noexcept override;
  hal::CanErrorState error_state() const noexcept override { return inner_.error_state(); }

 private:
  hal::CanPort& inner_;
  const hal::Clock& clock_;
  CandumpLog& log_;
  ReceiveStamp receives_;
};

}  // namespace erm::drivers
