#include "drivers/rt/rt_setup.hpp"

#include <alloca.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

namespace erm::drivers {
namespace {

// Stack left untouched below the prefaulted block, for this function's callers and the signal
// frames the kernel may push.
constexpr std::size_t kStackHeadroomBytes = 64 * 1024;
constexpr std::size_t kPageBytes = 4096;
// With an unlimited stack rlimit the check below cannot protect us; nobody needs more than this.
constexpr std::size_t kMaxPrefaultBytes = 64 * 1024 * 1024;

RtSetupEntry outcome_of(RtStep step, int rc, int error_number) noexcept {
  if (rc == 0) return {step, RtOutcome::done, 0};
  const bool permission = error_number == EPERM || error_number == EACCES || error_number == ENOMEM;
  return {step, permission ? RtOutcome::not_permitted : RtOutcome::failed, error_number};
}

RtSetupEntry lock_memory() noexcept {
  const int rc = mlockall(MCL_CURRENT | MCL_FUTURE);
  return outcome_of(RtStep::lock_memory, rc, errno);
}

// Not inlined, so the block really is carved from this frame and released on return; the
// pages stay mapped (and, after mlockall, locked) for the ticks that follow. The firmware's one
// frame of a size chosen at run time (-Wstack-usage would refuse it): start-up only, capped at
// kMaxPrefaultBytes and at the stack's own limit.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstack-usage="
[[gnu::noinline]] RtSetupEntry prefault_stack(std::size_t bytes) noexcept {
  if (bytes > kMaxPrefaultBytes) return {RtStep::prefault_stack, RtOutcome::failed, E2BIG};
  rlimit limit{};
  if (getrlimit(RLIMIT_STACK, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      bytes + kStackHeadroomBytes > limit.rlim_cur) {
    return {RtStep::prefault_stack, RtOutcome::failed, E2BIG};
  }
  auto* block = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kPageBytes) block[i] = 0;
  block[bytes - 1] = 0;
  return {RtStep::prefault_stack, RtOutcome::done, 0};
}
#pragma GCC diagnostic pop

RtSetupEntry fifo_priority(int priority) noexcept {
  sched_param param{};
  param.sched_priority = priority;
  const int rc = sched_setscheduler(0, SCHED_FIFO, &param);
  return outcome_of(RtStep::fifo_priority, rc, errno);
}

RtSetupEntry cpu_affinity(int cpu) noexcept {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return {RtStep::cpu_affinity, RtOutcome::failed, EINVAL};
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  const int rc = sched_setaffinity(0, sizeof(set), &set);
  return outcome_of(RtStep::cpu_affinity, rc, errno);
}

}  // namespace

RtSetupReport apply_rt_setup(const RtSetupConfig& config) noexcept {
  RtSetupReport report;
  // Memory first, so the stack pages touched next are locked as they appear.
  if (config.lock_memory) (void)report.try_push_back(lock_memory());
  if (config.prefault_stack_bytes > 0) (void)report.try_push_back(prefault_stack(config.prefault_stack_bytes));
  if (config.fifo_priority != 0) (void)report.try_push_back(fifo_priority(config.fifo_priority));
  if (config.cpu >= 0) (void)report.try_push_back(cpu_affinity(config.cpu));
  return report;
}

const char* to_string(RtStep step) noexcept {
  switch (step) {
    case RtStep::lock_memory: return "lock_memory";
    case RtStep::prefault_stack: return "prefault_stack";
    case RtStep::fifo_priority: return "fifo_priority";
    case RtStep::cpu_affinity: return "cpu_affinity";
  }
  return "unknown";
}

const char* to_string(RtOutcome outcome) noexcept {
  switch (outcome) {
    case RtOutcome::done: return "done";
    case RtOutcome::not_permitted: return "not_permitted";
    case RtOutcome::failed: return "failed";
  }
  return "unknown";
}

const char* error_text(const RtSetupEntry& entry) noexcept {
  if (entry.error_number == 0) return "";
  const char* text = strerrordesc_np(entry.error_number);  // glibc >= 2.32; thread-safe, static text
  return text != nullptr ? text : "unknown error";
}

std::size_t heap_in_use_bytes() noexcept {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;  // chunks in the heap, and large ones mapped on their own
}

}  // namespace erm::drivers
