#pragma once
// Counts heap allocations so a test can prove a code path allocates nothing:
//
//   erm::test::AllocationScope scope;
//   detector.step(e);
//   REQUIRE(scope.allocations() == 0);
//
// Linking the test support replaces the global operator new/delete (every form) and, outside
// sanitizer builds, the C allocation functions (malloc, calloc, realloc, aligned_alloc,
// posix_memalign, memalign). Under AddressSanitizer the sanitizer owns malloc, so there only
// operator new is counted: counts_c_allocations() says which.

#include <cstdint>

namespace erm::test {

std::uint64_t total_allocations() noexcept;  // process-wide, all threads, since start
std::uint64_t total_deallocations() noexcept;

bool counts_c_allocations() noexcept;

class AllocationScope {
 public:
  AllocationScope() noexcept : allocations_at_start_(total_allocations()),
                               deallocations_at_start_(total_deallocations()) {}
  std::uint64_t allocations() const noexcept { return total_allocations() - allocations_at_start_; }
  std::uint64_t deallocations() const noexcept {
    return total_deallocations() - deallocations_at_start_;
  }

 private:
  std::uint64_t allocations_at_start_;
  std::uint64_t deallocations_at_start_;
};

// `p`, passed through code the optimiser cannot see into, so that a positive control's
// new/delete pair is not elided.
[[gnu::noinline]] inline void* opaque(void* p) {
  asm volatile(""
               :
               : "r"(p)
               : "memory");
  return p;
}

}  // namespace erm::test
