#pragma once
// The alive counter of our CAN messages (byte 6, 0..15), after AUTOSAR E2E: the sender counts
// every frame it sends; the receiver checks that each frame moved the count on by a little.
//
//   delta = (counter - last accepted counter) mod 16
//   first frame after construction/reset -> initial          accepted
//   delta 1                              -> ok               accepted
//   delta 2..max_delta                   -> ok_some_lost     accepted: the frames in between were lost
//   delta 0                              -> repeated         refused: a frozen or replaying sender
//   delta > max_delta                    -> wrong_sequence   refused, and the check re-synchronises
//
// Re-synchronising on a wrong_sequence (taking its counter as the new reference) means one
// frame is lost after a long gap or a sender restart, not all of them: the next frame with
// delta 1 is accepted again. Whether the data may be trusted again at once is the caller's
// decision (its timeouts run meanwhile). A repeated frame does not move the reference.

#include <cstdint>

namespace erm::codec {

inline constexpr std::uint8_t kAliveCounterModulo = 16;

enum class CounterVerdict : std::uint8_t { initial,
                                           ok,
                                           ok_some_lost,
                                           repeated,
                                           wrong_sequence };

constexpr bool accepted(CounterVerdict verdict) noexcept {
  return verdict == CounterVerdict::initial || verdict == CounterVerdict::ok ||
         verdict == CounterVerdict::ok_some_lost;
}

const char* to_string(CounterVerdict verdict) noexcept;  // stable, lower-case, never null

// Receiver side: one instance per received message.
class AliveCounterCheck {
 public:
  // max_delta is clamped to 1..15: delta 1 is always fine, and 16 would be a repeat.
  explicit AliveCounterCheck(std::uint8_t max_delta = 2) noexcept;

  // `counter` is taken mod 16 (the decoders deliver 0..15 anyway).
  CounterVerdict check(std::uint8_t counter) noexcept;

  // Forget the reference: the next frame is `initial` (e.g. after a timeout of the message).
  void reset() noexcept;

  std::uint8_t max_delta() const noexcept { return max_delta_; }

 private:
  std::uint8_t max_delta_;
  std::uint8_t last_counter_ = 0;
  bool synchronised_ = false;
};

// Sender side: 0, 1, ..., 15, 0, ...
class AliveCounter {
 public:
  std::uint8_t next() noexcept;

 private:
  std::uint8_t next_ = 0;
};

}  // namespace erm::codec
