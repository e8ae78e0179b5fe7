#pragma once
// Loads from a shared mapping that another process can shrink: after an ftruncate below the
// mapped size, touching a page past the object's new end raises SIGBUS, and by default the
// process dies. A reader that must survive that (the camera channel: a broken or hostile writer
// must give a camera fault and the failsafe, not kill erm-ecu) guards its loads:
//
//   sigjmp_buf env;
//   if (sigsetjmp(env, 0) != 0) return failed();   // SIGBUS inside [begin, end): back here
//   BusErrorGuard::arm(env, begin, end);
//   ... loads from the mapping ...
//   BusErrorGuard::disarm();
//
// The handler (installed once, process-wide, by install()) jumps back only for a fault inside the
// armed range of the faulting thread; any other SIGBUS goes to the handler that was there before
// (by default: the process dies as it would have). sigsetjmp without the signal mask and a
// thread-local range make arming two stores: no system call on the tick path.

#include <csetjmp>
#include <cstddef>

namespace erm::drivers {

class BusErrorGuard {
 public:
  // Installs the SIGBUS handler (once; later calls do nothing). False if sigaction failed.
  static bool install() noexcept;
  static void arm(sigjmp_buf& env, const void* begin, std::size_t bytes) noexcept;
  static void disarm() noexcept;
};

}  // namespace erm::drivers
