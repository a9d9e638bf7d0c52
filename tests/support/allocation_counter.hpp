#pragma once
// Counting replacement of the global operator new, for the tests that prove a
// real-time path does not allocate (DESIGN §1). Link the `carenav_test_alloc_hook`
// object library; it replaces every operator new form for the whole test binary.
#include <cstdint>

namespace carenav::testing {

/// Heap allocations (any operator new form) made by the calling thread so far.
std::uint64_t thread_allocations();

/// Counts the calling thread's allocations from construction on.
class AllocationScope {
 public:
  AllocationScope() : start_(thread_allocations()) {}
  std::uint64_t count() const { return thread_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace carenav::testing
