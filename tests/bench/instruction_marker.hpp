#pragma once
// Markers for counting the instructions of one tick under qemu-user (erm-bench tick --marks).
// Each is a prctl() call with an option no kernel knows (it fails with EINVAL and changes
// nothing); the instruction-count plugin (tests/bench/qemu_insn_plugin.cpp) sees the system
// call and records the guest's instruction count there, so the count between a begin and an end
// marker is the instructions of exactly that code: deterministic, whatever the host is doing.
// Natively a marker costs one system call (~1 us), outside the timed region.

#include <sys/syscall.h>
#include <unistd.h>

#include <cstdint>

namespace erm::bench {

inline constexpr long kMarkerBegin = 0x45524d00;  // "ERM\0": the plugin records the count
inline constexpr long kMarkerEnd = 0x45524d01;    // the plugin writes "TAG INSTRUCTIONS" since the begin

// `tag` names what is measured (erm-bench tick: the response step, 0 while monitoring).
inline void instruction_marker(long which, std::uint32_t tag) noexcept {
  (void)syscall(SYS_prctl, which, static_cast<long>(tag), 0L, 0L, 0L);
}

}  // namespace erm::bench
