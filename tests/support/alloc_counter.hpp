#pragma once
// Counts heap allocations for tests: allocations() is the number of malloc calls so far in
// this program (with glibc, operator new and Eigen's allocations end in malloc, so this is
// every allocation, the DDS vendors' own included). A test reads it before and after the
// region it guards. Link digitus_test_alloc. Compiled out under AddressSanitizer, whose
// allocator cannot be replaced: allocation_counting_available() is then false.
namespace digitus::testing {

bool allocation_counting_available();
long allocations();
/// Makes exactly one allocation (in another translation unit, so it cannot be elided): a
/// test calls it to show that its counter sees allocations, i.e. that it can fail.
void allocate_once();

}  // namespace digitus::testing
