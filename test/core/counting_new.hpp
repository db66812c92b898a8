// SPDX-License-Identifier: Apache-2.0
#pragma once

// A counting replacement of the global operator new/delete, for the tests that prove a step
// allocates nothing. It DEFINES the replacement functions, so include it from exactly one
// source file of an executable (realtime_test.cpp, protocol_alloc_test.cpp,
// wire_alloc_test.cpp, path_follower_test.cpp). While g_counting is true every allocation
// through operator new (single, array and nothrow forms) adds one to g_allocations.
// Memory comes from malloc and goes back to free in every form, so nothing allocated by the
// library's own operator new is ever freed here (AddressSanitizer would report the mismatch).

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void* countedMalloc(std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
}  // namespace

// A replacement operator new built on malloc must free with free(); GCC 12 cannot tell a
// replaced global operator from the standard one and warns (-Wmismatched-new-delete) at -O2.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (void* p = countedMalloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = countedMalloc(n)) return p;
  throw std::bad_alloc();
}
// std::stable_sort's temporary buffer, among others, uses the nothrow form.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return countedMalloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return countedMalloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
