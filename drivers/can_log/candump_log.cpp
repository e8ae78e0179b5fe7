#include "drivers/can_log/candump_log.hpp"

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

base::Expected<std::unique_ptr<CandumpLog>> CandumpLog::open(const std::string& path, std::string interface) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (!file) return base::Expected<std::unique_ptr<CandumpLog>>::failure("--log " + base::quote(path) + ": " + std::strerror(errno));
  return base::Expected<std::unique_ptr<CandumpLog>>::success(std::unique_ptr<CandumpLog>(new CandumpLog(file, path, std::move(interface))));
}

CandumpLog::CandumpLog(std::FILE* file, std::string path, std::string interface)
    : file_(file), path_(std::move(path)), interface_(std::move(interface)), queue_(kQueueFrames) {
  writer_ = std::thread([this] { write_loop(); });
}

CandumpLog::~CandumpLog() {
  stop_.store(true, std::memory_order_release);
  writer_.join();
  std::fclose(file_);
}

void CandumpLog::record(hal::TimePoint time, const hal::CanFrame& frame) noexcept {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= queue_.size()) {
    ++dropped_;
    return;
  }
  queue_[head % queue_.size()] = Entry{time, frame};
  head_.store(head + 1, std::memory_order_release);
}

std::uint64_t CandumpLog::drain() {
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  for (; tail != head; ++tail) {
    const Entry& entry = queue_[tail % queue_.size()];
    char line[kCandumpLineMax];
    const std::size_t length = format_candump_line(line, entry.time, interface_, entry.frame);
    line[length] = '\n';  // over the NUL: the line is written by length
    std::fwrite(line, 1, length + 1, file_);
    tail_.store(tail + 1, std::memory_order_release);
  }
  std::fflush(file_);
  return tail;
}

void CandumpLog::write_loop() {
  while (!stop_.load(std::memory_order_acquire)) {
    (void)drain();
    std::this_thread::sleep_for(kWritePeriod);
  }
  (void)drain();  // what was recorded before the stop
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
