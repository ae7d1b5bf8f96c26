// Counts heap allocations made by this process while a scope is active (Drake's LimitMalloc idea).
// malloc, calloc, realloc, the aligned allocators and so every operator new are interposed in the
// test executable; the counts are exact for the code that runs on the calling thread and others.
#pragma once

#include <cstddef>

namespace seaic_test {

/// True when the interposition works in this build (false under sanitizers, which own malloc).
bool allocation_counting_available();

/// Counts allocations from construction to destruction, or to `count()`.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Allocations seen since construction, on every thread.
  std::size_t count() const;
  /// Allocations made by the constructing thread since construction (call it from that thread).
  std::size_t count_this_thread() const;

 private:
  std::size_t start_, thread_start_;
};

}  // namespace seaic_test
