// SPDX-License-Identifier: MIT
// A global operator new that counts its calls while a CountingAllocations (every thread) or a
// CountingThisThread (the calling thread) is alive, for the real-time tests ("nothing allocated
// per frame in steady state"). Replaces the program's
// operator new and delete: include it in exactly one translation unit of a test binary.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace asee_test {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_thread_allocations{0};
inline thread_local bool t_counting = false;

/// Counts the allocations of every thread made during its lifetime.
struct CountingAllocations {
  CountingAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountingAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

/// Counts the calling thread's allocations during its lifetime (e.g. one real-time callback,
/// while other threads allocate as they please), adding to g_thread_allocations.
struct CountingThisThread {
  CountingThisThread() { t_counting = true; }
  ~CountingThisThread() { t_counting = false; }
  CountingThisThread(const CountingThisThread&) = delete;
  CountingThisThread& operator=(const CountingThisThread&) = delete;
};
}  // namespace asee_test

// GCC takes the malloc/free pair for a mismatch; it is the replacement's own pair.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (asee_test::g_counting.load(std::memory_order_relaxed))
    asee_test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (asee_test::t_counting) asee_test::g_thread_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
