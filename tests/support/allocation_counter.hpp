// Counting the heap allocations of a test executable, to check that integration steps make none.
//
// allocation_counter.cpp replaces every global operator new and delete and, with glibc, malloc
// (Eigen's dynamic-size storage calls malloc, not operator new). A replacement acts on the whole
// executable, so the file is compiled into one test executable only (test_perf, which holds every
// no-allocation test), not into the support library that all of them link.
#pragma once

namespace twip::test {

/// The number of allocations made so far in this process (operator new in every form, and
/// malloc with glibc). Tests compare it before and after the code under test.
long AllocationCount();

}  // namespace twip::test
