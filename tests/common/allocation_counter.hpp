// Counts the heap allocations of a test executable (calls of operator new
// and operator new[]). Include from exactly one translation unit per
// executable (each tests/<domain>/<name>_test.cpp is its own executable).
//
// Normally it replaces the global operator new/delete. Under ThreadSanitizer
// it cannot: TSan's runtime defines operator new itself and is linked whole,
// so a second definition does not link. There the test executables that
// include this header are linked with -Wl,--wrap=_Znwm,--wrap=_Znam
// (tests/CMakeLists.txt): the calls of operator new(size_t) and new[] from
// the executable's own code (tests, libspot, the tools) reach the counting
// wrappers below, which forward to TSan's. (A malloc hook would also count
// LLVM libomp's own lazily allocated per-thread buffers.)
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_THREAD__)
#define SPOT_TEST_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SPOT_TEST_THREAD_SANITIZER 1
#endif
#endif

namespace spot::test {
inline std::atomic<long> g_allocations{0};
// Heap allocations made by this process so far.
inline long allocation_count() { return g_allocations.load(); }
}  // namespace spot::test

#if defined(SPOT_TEST_THREAD_SANITIZER)
// The mangled operator new(std::size_t) and operator new[](std::size_t).
extern "C" void* __real__Znwm(std::size_t n);
extern "C" void* __real__Znam(std::size_t n);
extern "C" void* __wrap__Znwm(std::size_t n) {
  ++spot::test::g_allocations;
  return __real__Znwm(n);
}
extern "C" void* __wrap__Znam(std::size_t n) {
  ++spot::test::g_allocations;
  return __real__Znam(n);
}
#else
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++spot::test::g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif
