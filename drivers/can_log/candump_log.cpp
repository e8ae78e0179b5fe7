#include "drivers/can_log/candump_log.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

#include "hal/base/message_text.hpp"

namespace erm::drivers {
namespace {

constexpr auto kWritePeriod = std::chrono::milliseconds(10);

void append_hex(std::string& out, std::uint64_t value, int digits) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (int i = digits - 1; i >= 0; --i) out += kHex[(value >> (4 * i)) & 0xFU];
}

}  // namespace

std::string candump_line(hal::TimePoint time, std::string_view interface, const hal::CanFrame& frame) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(time.time_since_epoch()).count();
  const long long seconds = ns >= 0 ? ns / 1'000'000'000 : 0;
  const long long micros = ns >= 0 ? (ns % 1'000'000'000) / 1000 : 0;
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "(%010lld.%06lld) ", seconds, micros);
  std::string line = stamp;
  line.append(interface);
  line += ' ';
  append_hex(line, frame.id, frame.extended_id ? 8 : 3);
  line += '#';
  if (frame.fd) {
    line += '#';
    append_hex(line, frame.bit_rate_switch ? 1U : 0U, 1);
  }
  const std::size_t length = std::min<std::size_t>(frame.length, hal::kMaxFdLength);
  for (std::size_t i = 0; i < length; ++i) append_hex(line, frame.data[i], 2);
  return line;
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
    const std::string line = candump_line(entry.time, interface_, entry.frame);
    std::fputs(line.c_str(), file_);
    std::fputc('\n', file_);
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
