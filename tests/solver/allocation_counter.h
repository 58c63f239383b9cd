#pragma once
// Counts heap allocations made through operator new on the calling thread, so that a test can
// assert that a realtime path allocates nothing (the test binary replaces operator new).

#include <cstdint>

namespace hapfem::testing {

/// Allocations made by this thread since it started.
int64_t ThreadAllocationCount();

/// Allocations made by this thread during the lifetime of the scope.
class AllocationScope {
 public:
  AllocationScope() : start_(ThreadAllocationCount()) {}
  int64_t count() const { return ThreadAllocationCount() - start_; }

 private:
  int64_t start_;
};

}  // namespace hapfem::testing
