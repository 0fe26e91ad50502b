#pragma once
// Replaces the global operator new with one that counts the allocations made while counting
// is on: allocations per tick in bench/, none in a steady tick in tests/. Include it in one
// translation unit of a binary.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace gazecast::counting_new {
inline std::atomic<bool> on{false};
inline std::atomic<std::uint64_t> allocations{0};
}  // namespace gazecast::counting_new

void* operator new(std::size_t bytes) {
  if (gazecast::counting_new::on.load(std::memory_order_relaxed))
    gazecast::counting_new::allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(bytes == 0 ? 1 : bytes)) return p;
  throw std::bad_alloc();
}
// GCC sees through the pair above and below and takes free() of new's memory for a mismatch.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
