#pragma once
// Heap-allocation counting for the unit tests: the proof that real-time code (everything
// marked "real-time safe") does not allocate.
//
// allocation_counter.cpp replaces the global operator new and delete, every form, for the
// whole test binary. On glibc builds without AddressSanitizer/ThreadSanitizer it also replaces
// malloc, calloc, realloc, free, aligned_alloc, posix_memalign and memalign (forwarding to
// glibc's own), so allocations that bypass operator new are caught as well -- notably Eigen's
// dynamic-size temporaries, which use std::malloc. Under the sanitizers (which own malloc)
// only operator new is counted; counts_malloc() tells which.
//
// Usage, in any test of the binary:
//
//   #include "allocation_counter.hpp"
//   ...build everything first (construction may allocate)...
//   const ambd::test::AllocationCounter counter;
//   for (int k = 0; k < 100000; ++k) pid.step(error[k % n]);
//   EXPECT_EQ(counter.allocations(), 0u);
//
// Counts are process-wide (all threads): keep other threads quiet while counting. gtest's
// assertion macros allocate only when they fail, so assert after the measured loop.
#include <cstddef>

namespace ambd::test {

/// Heap allocations since the program started: operator new of every form, plus the malloc
/// family when counts_malloc() (realloc counts as one allocation).
[[nodiscard]] std::size_t allocations() noexcept;
/// Heap releases since the program started: operator delete, plus free when counts_malloc().
[[nodiscard]] std::size_t deallocations() noexcept;
/// True if malloc, calloc, realloc and free are counted too (glibc without sanitizers).
[[nodiscard]] bool counts_malloc() noexcept;

/// The allocations and deallocations made since this object was constructed.
class AllocationCounter {
 public:
  AllocationCounter() noexcept
      : allocations_(test::allocations()), deallocations_(test::deallocations()) {}

  [[nodiscard]] std::size_t allocations() const noexcept {
    return test::allocations() - allocations_;
  }
  [[nodiscard]] std::size_t deallocations() const noexcept {
    return test::deallocations() - deallocations_;
  }

 private:
  std::size_t allocations_;
  std::size_t deallocations_;
};

}  // namespace ambd::test
