// Counts global operator new calls, for the no-allocation tests. Include this header in exactly
// ONE translation unit of a test executable: it replaces the global allocation functions of
// that executable (the replacements allocate as usual and only count while counting is on).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace lpv_tracker {
namespace test {

inline std::atomic<bool> allocation_counting{false};
inline std::atomic<long> allocation_count{0};

/// The number of operator new calls (any form) made while f runs.
template <typename F>
long count_allocations(F&& f) {
  allocation_count = 0;
  allocation_counting = true;
  f();
  allocation_counting = false;
  return allocation_count.load();
}

inline void* counted_allocation(std::size_t n, std::size_t align) {
  if (allocation_counting.load(std::memory_order_relaxed)) ++allocation_count;
  void* p = nullptr;
  if (posix_memalign(&p, std::max(align, sizeof(void*)), n == 0 ? 1 : n) != 0)
    throw std::bad_alloc();
  return p;
}

}  // namespace test
}  // namespace lpv_tracker

void* operator new(std::size_t n) {
  return lpv_tracker::test::counted_allocation(n, alignof(std::max_align_t));
}
void* operator new[](std::size_t n) {
  return lpv_tracker::test::counted_allocation(n, alignof(std::max_align_t));
}
void* operator new(std::size_t n, std::align_val_t a) {
  return lpv_tracker::test::counted_allocation(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return lpv_tracker::test::counted_allocation(n, std::size_t(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return lpv_tracker::test::counted_allocation(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return lpv_tracker::test::counted_allocation(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
