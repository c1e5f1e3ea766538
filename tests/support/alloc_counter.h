#pragma once
// Test-only heap allocation counter. The test binary replaces the global operator
// new/delete family and (outside AddressSanitizer builds, where ASan owns malloc) the C
// allocation functions, so any heap use anywhere in the process is counted.
//
//   gendp::test::AllocCounter counter;
//   for (int i = 0; i < 100; ++i) step();
//   EXPECT_EQ(counter.allocations(), 0u);
#include <cstdint>

namespace gendp::test {

// Cumulative number of allocations (new, new[], malloc, calloc, realloc, aligned forms)
// in the process since start, all threads.
std::uint64_t total_allocations();
// Whether malloc/calloc/realloc are counted too (false under AddressSanitizer).
bool counts_malloc();

class AllocCounter {
 public:
  AllocCounter() : start_(total_allocations()) {}
  std::uint64_t allocations() const { return total_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace gendp::test
