#pragma once
/// Counts heap allocations, so that a test or a benchmark can prove a loop
/// makes none. Include it in exactly one translation unit of a program: it
/// replaces the global operator new and delete. The nothrow forms are
/// replaced too, so every allocation this pairs with free() came from
/// malloc() here (AddressSanitizer checks that pairing).

#include <atomic>
#include <cstdlib>
#include <new>

namespace asmc_testing {
inline std::atomic<long> g_allocations{0};
inline long Allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace asmc_testing

void* operator new(std::size_t n) {
  asmc_testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  asmc_testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }  // NOLINT: pairs with the malloc above
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
