#pragma once
// Counts heap allocations by replacing the global operator new/delete with malloc/free: include
// it in exactly one file of a test program (not under the sanitizers, which own the allocator).
// `allocations` is the running count.

// Replacing the global operator new/delete makes GCC 12 at -O3 report false
// -Wmismatched-new-delete (it pairs its built-in notion of new with our free) and -Wrestrict (in
// inlined std::string concatenation, GCC PR 105329). Both concern this scaffolding only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
