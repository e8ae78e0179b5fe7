// Replacement allocation functions that count, then forward to glibc's allocator.
// Under AddressSanitizer, malloc and friends belong to the sanitizer: only operator new and
// delete are replaced there, and they allocate through malloc so the sanitizer still sees it.

#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define ERM_COUNT_C_ALLOCATIONS 0
#else
#define ERM_COUNT_C_ALLOCATIONS 1
#endif

namespace {

std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_deallocations{0};

void count_allocation() noexcept { g_allocations.fetch_add(1, std::memory_order_relaxed); }
void count_deallocation(void* p) noexcept {
  if (p != nullptr) g_deallocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if ERM_COUNT_C_ALLOCATIONS
extern "C" {
// glibc's own entry points, exported for exactly this purpose.
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) noexcept {
  count_deallocation(p);
  __libc_free(p);
}
}  // extern "C"

namespace {
void* raw_allocate(std::size_t size, std::size_t alignment) noexcept {
  return alignment <= alignof(std::max_align_t) ? __libc_malloc(size) : __libc_memalign(alignment, size);
}
void raw_free(void* p) noexcept { __libc_free(p); }
}  // namespace
#else
namespace {
void* raw_allocate(std::size_t size, std::size_t alignment) noexcept {
  if (alignment <= alignof(std::max_align_t)) return std::malloc(size);
  void* p = nullptr;
  return posix_memalign(&p, alignment, size) == 0 ? p : nullptr;
}
void raw_free(void* p) noexcept { std::free(p); }
}  // namespace
#endif

namespace {

void* counted_new(std::size_t size, std::size_t alignment) {
  count_allocation();
  void* p = raw_allocate(size == 0 ? 1 : size, alignment);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* counted_new_nothrow(std::size_t size, std::size_t alignment) noexcept {
  count_allocation();
  return raw_allocate(size == 0 ? 1 : size, alignment);
}

void counted_delete(void* p) noexcept {
  count_deallocation(p);
  raw_free(p);
}

constexpr std::size_t kDefault = alignof(std::max_align_t);

}  // namespace

namespace erm::test {

std::uint64_t total_allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }
std::uint64_t total_deallocations() noexcept {
  return g_deallocations.load(std::memory_order_relaxed);
}
bool counts_c_allocations() noexcept { return ERM_COUNT_C_ALLOCATIONS != 0; }

}  // namespace erm::test

// With the C functions replaced, raw_allocate does not count a second time: it calls glibc directly.
void* operator new(std::size_t n) { return counted_new(n, kDefault); }
void* operator new[](std::size_t n) { return counted_new(n, kDefault); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n, kDefault); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n, kDefault); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_delete(p); }
