// Replaces the global operator new/delete of a test executable to count heap
// allocations. Include from exactly one translation unit per executable
// (each tests/<domain>/<name>_test.cpp is its own executable).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace spot::test {
inline std::atomic<long> g_allocations{0};
// Heap allocations made by this process so far.
inline long allocation_count() { return g_allocations.load(); }
}  // namespace spot::test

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
