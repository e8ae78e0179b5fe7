#include "runtime/codec/alive_counter.hpp"

#include <algorithm>

namespace erm::codec {
namespace {

constexpr std::uint8_t kCounterMask = kAliveCounterModulo - 1;

}  // namespace

const char* to_string(CounterVerdict verdict) noexcept {
  switch (verdict) {
    case CounterVerdict::initial: return "initial";
    case CounterVerdict::ok: return "ok";
    case CounterVerdict::ok_some_lost: return "ok_some_lost";
    case CounterVerdict::repeated: return "repeated";
    case CounterVerdict::wrong_sequence: return "wrong_sequence";
  }
  return "unknown";
}

AliveCounterCheck::AliveCounterCheck(std::uint8_t max_delta) noexcept
    : max_delta_(std::clamp<std::uint8_t>(max_delta, 1, kAliveCounterModulo - 1)) {}

CounterVerdict AliveCounterCheck::check(std::uint8_t counter) noexcept {
  const auto current = static_cast<std::uint8_t>(counter & kCounterMask);
  if (!synchronised_) {
    synchronised_ = true;
    last_counter_ = current;
    return CounterVerdict::initial;
  }
  const auto delta = static_cast<std::uint8_t>((current - last_counter_) & kCounterMask);
  if (delta == 0) return CounterVerdict::repeated;
  last_counter_ = current;  // accepted or re-synchronised: either way the new reference
  if (delta == 1) return CounterVerdict::ok;
  return delta <= max_delta_ ? CounterVerdict::ok_some_lost : CounterVerdict::wrong_sequence;
}

void AliveCounterCheck::reset() noexcept {
  synchronised_ = false;
  last_counter_ = 0;
}

std::uint8_t AliveCounter::next() noexcept {
  const std::uint8_t counter = next_;
  next_ = static_cast<std::uint8_t>((next_ + 1) & kCounterMask);
  return counter;
}

}  // namespace erm::codec
