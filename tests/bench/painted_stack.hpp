#pragma once
// The stack high-water mark of some code, measured by painting: the code runs on a thread whose
// stack is a buffer of ours, filled with a pattern beforehand; afterwards the deepest byte no
// longer holding the pattern tells how much of it was ever used. What it measures is the whole
// thread (the code plus the thread's own start frames, a few hundred bytes), every path the code
// took; a path not taken is not measured (the compiler's -fstack-usage sum covers that:
// toolchain/ecu/stack_report.py).

#include <pthread.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace erm::bench {

inline constexpr std::uint8_t kStackPaint = 0xA5;

// Runs `work()` on a painted stack of `bytes` and returns the bytes of it used (0 if the thread
// could not be started). `bytes` must be a multiple of the page size.
template <class Work>
std::size_t painted_stack_use(Work& work, std::size_t bytes) {
  std::vector<std::uint8_t> stack(bytes + 4096);
  auto* base = reinterpret_cast<std::uint8_t*>((reinterpret_cast<std::uintptr_t>(stack.data()) + 4095) & ~std::uintptr_t{4095});
  std::memset(base, kStackPaint, bytes);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstack(&attr, base, bytes);
  pthread_t thread;
  auto run = [](void* w) -> void* {
    (*static_cast<Work*>(w))();
    return nullptr;
  };
  const bool started = pthread_create(&thread, &attr, run, &work) == 0;
  pthread_attr_destroy(&attr);
  if (!started) return 0;
  pthread_join(thread, nullptr);
  // The stack grows down: the lowest byte not holding the paint is the deepest the thread went.
  std::size_t untouched = 0;
  while (untouched < bytes && base[untouched] == kStackPaint) ++untouched;
  return bytes - untouched;
}

}  // namespace erm::bench
