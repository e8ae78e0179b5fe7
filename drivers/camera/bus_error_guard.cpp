#include "drivers/camera/bus_error_guard.hpp"

#include <signal.h>

#include <atomic>
#include <csignal>

namespace erm::drivers {
namespace {

struct ArmedRange {
  sigjmp_buf* env = nullptr;
  const char* begin = nullptr;
  const char* end = nullptr;
};

// Initial-exec TLS: reading it in a signal handler touches no allocator.
__attribute__((tls_model("initial-exec"))) thread_local ArmedRange t_armed{};
struct sigaction g_previous {};
std::atomic<bool> g_installed{false};

void on_sigbus(int signal, siginfo_t* info, void* context) {
  const ArmedRange armed = t_armed;
  const char* at = static_cast<const char*>(info->si_addr);
  if (armed.env != nullptr && at >= armed.begin && at < armed.end) {
    t_armed = {};
    siglongjmp(*armed.env, 1);
  }
  // Not a guarded load: what would have happened without the guard.
  if ((g_previous.sa_flags & SA_SIGINFO) != 0 && g_previous.sa_sigaction != nullptr) {
    g_previous.sa_sigaction(signal, info, context);
  } else if (g_previous.sa_handler != SIG_IGN && g_previous.sa_handler != SIG_DFL && g_previous.sa_handler != nullptr) {
    g_previous.sa_handler(signal);
  } else {
    ::signal(SIGBUS, SIG_DFL);
    ::raise(SIGBUS);
  }
}

}  // namespace

bool BusErrorGuard::install() noexcept {
  if (g_installed.exchange(true)) return true;
  struct sigaction action {};
  action.sa_sigaction = on_sigbus;
  action.sa_flags = SA_SIGINFO | SA_NODEFER;  // a jump out leaves SIGBUS unblocked
  sigemptyset(&action.sa_mask);
  if (::sigaction(SIGBUS, &action, &g_previous) != 0) {
    g_installed = false;
    return false;
  }
  return true;
}

void BusErrorGuard::arm(sigjmp_buf& env, const void* begin, std::size_t bytes) noexcept {
  const char* b = static_cast<const char*>(begin);
  t_armed = {&env, b, b + bytes};
  std::atomic_signal_fence(std::memory_order_seq_cst);  // the range is set before the loads it guards
}

void BusErrorGuard::disarm() noexcept {
  std::atomic_signal_fence(std::memory_order_seq_cst);
  t_armed = {};
}

}  // namespace erm::drivers
