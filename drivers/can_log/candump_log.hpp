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

#include <atomic>
#include <cstdint>
#include <cstdio>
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

  // Creates (truncates) `path` and starts the writer. Error, one line: "--log 'x/y.log': No such file or directory".
  static base::Expected<std::unique_ptr<CandumpLog>> open(const std::string& path, std::string interface);

  // Stops the writer after it has written everything queued; closes the file.
  ~CandumpLog();
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;

  // From the one thread that owns the port: a copy into the queue, lock-free, never blocks.
  void record(hal::TimePoint time, const hal::CanFrame& frame) noexcept;

  std::uint64_t recorded() const noexcept { return head_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_; }  // queue full: the writer fell behind
  const std::string& path() const noexcept { return path_; }

 private:
  struct Entry {
    hal::TimePoint time{};
    hal::CanFrame frame{};
  };
  CandumpLog(std::FILE* file, std::string path, std::string interface);
  void write_loop();
  std::uint64_t drain();  // writes what is queued; returns the new tail

  std::FILE* file_;
  std::string path_;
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
