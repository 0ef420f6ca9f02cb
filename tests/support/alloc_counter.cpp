#include "alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>

namespace {
std::atomic<long> g_count{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
namespace digitus::testing {
bool allocation_counting_available() { return false; }
}  // namespace digitus::testing
#else
// glibc: operator new, Eigen's aligned_malloc and C code all end in malloc.
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) {
  g_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
namespace digitus::testing {
bool allocation_counting_available() { return true; }
}  // namespace digitus::testing
#endif

namespace digitus::testing {
long allocations() { return g_count.load(std::memory_order_relaxed); }
void allocate_once() { std::free(std::malloc(16)); }
}  // namespace digitus::testing
