#include "drivers/can_log/candump_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "hal/base/message_text.hpp"

namespace erm::drivers {
namespace {

constexpr auto kWritePeriod = std::chrono::milliseconds(10);

// Appends to a fixed line; never past its end (the last byte stays for the NUL).
struct LineWriter {
  char* out;
  std::size_t capacity;
  std::size_t length = 0;
  void put(char c) noexcept {
    if (length + 1 < capacity) out[length++] = c;
  }
  void hex(std::uint64_t value, int digits) noexcept {
    static constexpr char kHex[] = "0123456789ABCDEF";
    for (int i = digits - 1; i >= 0; --i) put(kHex[(value >> (4 * i)) & 0xFU]);
  }
  void decimal(long long value, int digits) noexcept {  // zero-padded to `digits`
    char reversed[20];
    int n = 0;
    do {
      reversed[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value > 0 && n < 20);
    for (int i = n; i < digits; ++i) put('0');
    while (n > 0) put(reversed[--n]);
  }
};

}  // namespace

std::size_t format_candump_line(char (&out)[kCandumpLineMax], hal::TimePoint time, std::string_view interface,
                                const hal::CanFrame& frame) noexcept {
  const auto ns = std::max<long long>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(time.time_since_epoch()).count());
  LineWriter line{out, kCandumpLineMax};
  line.put('(');
  line.decimal(ns / 1'000'000'000, 10);
  line.put('.');
  line.decimal((ns % 1'000'000'000) / 1000, 6);
  line.put(')');
  line.put(' ');
  for (const char c : interface.substr(0, 15)) line.put(c);
  line.put(' ');
  line.hex(frame.id, frame.extended_id ? 8 : 3);
  line.put('#');
  if (frame.fd) {
    line.put('#');
    line.hex(frame.bit_rate_switch ? 1U : 0U, 1);
  }
  const std::size_t length = std::min<std::size_t>(frame.length, hal::kMaxFdLength);
  for (std::size_t i = 0; i < length; ++i) line.hex(frame.data[i], 2);
  out[line.length] = '\0';
  return line.length;
}

std::string CandumpLog::check_path(const std::string& path) {
  const auto problem = [&](const std::string& what) { return "--log " + base::quote(path) + ": " + what; };
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return problem("a directory");
  const std::size_t slash = path.rfind('/');
  const std::string directory = slash == std::string::npos ? "." : slash == 0 ? "/"
                                                                              : path.substr(0, slash);
  if (::access(directory.c_str(), W_OK | X_OK) != 0) return problem(std::strerror(errno));
  return {};
}

base::Expected<std::unique_ptr<CandumpLog>> CandumpLog::open(const std::string& path, std::string interface) {
  using Result = base::Expected<std::unique_ptr<CandumpLog>>;
  if (std::string problem = check_path(path); !problem.empty()) return Result::failure(problem);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {  // /dev/null, a FIFO: in place
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return Result::failure("--log " + base::quote(path) + ": " + std::strerror(errno));
    return Result::success(std::unique_ptr<CandumpLog>(new CandumpLog(fd, path, {}, std::move(interface))));
  }
  // NAME.partial, or the first free NAME.partial.K: a kept one is a killed run's record.
  for (int k = 0; k < 100; ++k) {
    const std::string temporary = path + ".partial" + (k == 0 ? std::string() : "." + std::to_string(k));
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) return Result::success(std::unique_ptr<CandumpLog>(new CandumpLog(fd, path, temporary, std::move(interface))));
    if (errno != EEXIST) return Result::failure("--log " + base::quote(temporary) + ": " + std::strerror(errno));
  }
  return Result::failure("--log " + base::quote(path) + ": 100 kept .partial files beside it; remove them");
}

CandumpLog::CandumpLog(int fd, std::string path, std::string temporary, std::string interface)
    : fd_(fd), path_(std::move(path)), temporary_(std::move(temporary)), interface_(std::move(interface)), queue_(kQueueFrames) {
  writer_ = std::thread([this] { write_loop(); });
}

std::string CandumpLog::finish() {
  if (finished_) return {};
  finished_ = true;
  stop_.store(true, std::memory_order_release);
  writer_.join();  // after it, error_ is this thread's
  const bool regular = !temporary_.empty();
  if (error_ == 0 && regular && ::fsync(fd_) != 0) error_ = errno;  // a delayed ENOSPC shows here
  if (::close(fd_) != 0 && error_ == 0 && regular) error_ = errno;
  if (error_ == 0 && regular && ::rename(temporary_.c_str(), path_.c_str()) != 0) error_ = errno;
  if (error_ == 0) return {};
  if (regular) ::unlink(temporary_.c_str());
  return "--log " + base::quote(path_) + ": write failed after " + std::to_string(written()) + " lines: " + std::strerror(error_);
}

CandumpLog::~CandumpLog() { (void)finish(); }

void CandumpLog::record(hal::TimePoint time, const hal::CanFrame& frame) noexcept {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= queue_.size()) {
    ++dropped_;
    return;
  }
  queue_[head % queue_.size()] = Entry{time, frame};
  head_.store(head + 1, std::memory_order_release);
}

bool CandumpLog::write_all(const char* data, std::size_t bytes) {
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, data, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = n < 0 ? errno : EIO;
      return false;
    }
    data += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

void CandumpLog::drain() {
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  for (; tail != head; ++tail) {
    if (error_ == 0) {  // after a failed write, the rest is counted, not written
      const Entry& entry = queue_[tail % queue_.size()];
      char line[kCandumpLineMax];
      const std::size_t length = format_candump_line(line, entry.time, interface_, entry.frame);
      line[length] = '\n';  // over the NUL: the line is written by length
      if (write_all(line, length + 1)) written_.fetch_add(1, std::memory_order_release);
    }
    if (error_ != 0) unwritten_.fetch_add(1, std::memory_order_release);
    tail_.store(tail + 1, std::memory_order_release);
  }
}

void CandumpLog::write_loop() {
  while (!stop_.load(std::memory_order_acquire)) {
    drain();
    std::this_thread::sleep_for(kWritePeriod);
  }
  drain();  // what was recorded before the stop
}

base::Status LoggedCanPort::try_send(const hal::CanFrame& frame) noexcept {
  const base::Status status = inner_.try_send(frame);
  if (status == base::Status::ok) log_.record(clock_.now(), frame);
  return status;
}

base::Status LoggedCanPort::try_receive(hal::CanFrame& out) noexcept {
  const base::Status status = inner_.try_receive(out);
  if (status == base::Status::ok) log_.record(receives_ == ReceiveStamp::clock ? clock_.now() : out.receive_time, out);
  return status;
}

}  // namespace erm::drivers
