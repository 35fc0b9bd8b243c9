#pragma once
/// @file allocation_counter.hpp
/// Counts heap allocations in a test executable: the global operator new/delete are replaced
/// and malloc/calloc/realloc/free are interposed on glibc's __libc_* entry points (Eigen
/// allocates through std::malloc, not operator new). Include this header in exactly one
/// translation unit of a test executable (each tests/*_test.cpp is its own executable).
/// Under AddressSanitizer, which owns malloc, FMPC_COUNT_ALLOCATIONS is 0 and nothing is
/// replaced; tests should skip then.

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define FMPC_COUNT_ALLOCATIONS 0  // ASan owns malloc; the counter cannot be interposed
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FMPC_COUNT_ALLOCATIONS 0
#else
#define FMPC_COUNT_ALLOCATIONS 1
#endif
#else
#define FMPC_COUNT_ALLOCATIONS 1
#endif

namespace fmpc_test {
/// Allocations seen so far (monotone; compare two readings).
inline std::atomic<long> g_allocations{0};
}  // namespace fmpc_test
using fmpc_test::g_allocations;

#if FMPC_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_memalign(static_cast<std::size_t>(align), size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif
