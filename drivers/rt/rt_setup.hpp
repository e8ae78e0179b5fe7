#pragma once
// Real-time set-up of the firmware process, after ros-controls realtime_tools: every step is
// optional, is tried once at start-up (never on the tick path), and returns a report entry --
// done, or why not, with the errno text -- instead of aborting. A host tool or a container
// without CAP_SYS_NICE still runs; it just says it runs without real-time guarantees.
//
//   lock_memory      mlockall(MCL_CURRENT | MCL_FUTURE): no page faults from paged-out memory
//   prefault_stack   touches the first N bytes of stack so that later ticks never fault on it
//                    (the float VAE needs ~512 KiB of stack, see algorithms/vae/CMakeLists.txt)
//   fifo_priority    sched_setscheduler(SCHED_FIFO, p): the tick pre-empts ordinary work
//   cpu              sched_setaffinity to one CPU: no migrations, a stable cache

#include <cstddef>
#include <cstdint>

#include "hal/base/fixed_vector.hpp"

namespace erm::drivers {

struct RtSetupConfig {
  bool lock_memory = false;
  std::size_t prefault_stack_bytes = 0;  // 0: skip; at most 64 MiB and below RLIMIT_STACK - 64 KiB
  int fifo_priority = 0;                 // 0: skip; else 1..99 (sched_get_priority_max)
  int cpu = -1;                          // -1: skip; else the CPU index to pin to
};

enum class RtStep : std::uint8_t { lock_memory,
                                   prefault_stack,
                                   fifo_priority,
                                   cpu_affinity };

enum class RtOutcome : std::uint8_t {
  done,
  not_permitted,  // EPERM / EACCES or a resource limit: needs privileges (CAP_IPC_LOCK, CAP_SYS_NICE)
  failed,         // any other error, e.g. EINVAL for a CPU that does not exist
};

struct RtSetupEntry {
  RtStep step = RtStep::lock_memory;
  RtOutcome outcome = RtOutcome::done;
  int error_number = 0;  // errno of the failed call; 0 when done
};

using RtSetupReport = base::FixedVector<RtSetupEntry, 4>;

// Runs the requested steps in the order above; skipped steps have no entry.
RtSetupReport apply_rt_setup(const RtSetupConfig& config) noexcept;

// Bytes of heap the process holds now (glibc's mallinfo2: in use, not merely mapped). The
// firmware allocates only at start-up, so the differences across its start-up steps are its
// arenas by owner (erm-ecu --check --json).
std::size_t heap_in_use_bytes() noexcept;

const char* to_string(RtStep step) noexcept;
const char* to_string(RtOutcome outcome) noexcept;
// The errno's description ("Operation not permitted"), "" when done.
const char* error_text(const RtSetupEntry& entry) noexcept;

}  // namespace erm::drivers
