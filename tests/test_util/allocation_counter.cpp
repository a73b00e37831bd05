#include "tests/test_util/allocation_counter.h"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<long> count{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)

namespace kart::test {
bool countingAllocations() { return false; }
long heapAllocations() { return count.load(); }
}  // namespace kart::test

#else

// glibc's own allocator entry points, which the replacements forward to.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  ++count;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++count;
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) {
  ++count;
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  ++count;
  return __libc_memalign(alignment, size);
}
}

namespace kart::test {
bool countingAllocations() { return true; }
long heapAllocations() { return count.load(); }
}  // namespace kart::test

#endif
