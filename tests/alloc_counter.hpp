#pragma once
// Counts every heap allocation of the test process by interposing the C allocator (malloc,
// calloc, realloc, memalign, aligned_alloc, posix_memalign) over glibc's: Eigen allocates with
// malloc directly and operator new ends in malloc, so nothing escapes. Include it in exactly one
// translation unit of a test executable.
//
// Under the sanitizers (CADAPT_SANITIZED) their own allocator owns malloc: the hooks are left
// out and alloc_counting_available() is false, so tests skip their allocation assertions.

#include <atomic>
#include <cerrno>
#include <cstddef>

namespace cadapt::test {
inline std::atomic<long> g_allocations{0};
/// Allocations so far (0 forever when counting is not available).
inline long allocations() { return g_allocations.load(std::memory_order_relaxed); }
#ifdef CADAPT_SANITIZED
inline constexpr bool alloc_counting_available() { return false; }
#else
inline constexpr bool alloc_counting_available() { return true; }
#endif
}  // namespace cadapt::test

#ifndef CADAPT_SANITIZED
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  cadapt::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  cadapt::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  cadapt::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  cadapt::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  void* p = memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
