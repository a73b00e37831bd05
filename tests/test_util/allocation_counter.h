#pragma once
// Counts heap allocations of the test program, for tests that prove a real-time path
// allocates nothing. It replaces malloc, calloc, realloc and aligned_alloc (which Eigen and
// operator new both end in); not available under AddressSanitizer, which owns malloc.

namespace kart::test {

/// Whether this build counts (false under AddressSanitizer).
bool countingAllocations();

/// Heap allocations so far in this process.
long heapAllocations();

}  // namespace kart::test
