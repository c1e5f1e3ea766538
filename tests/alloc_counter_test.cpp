#include "tests/support/alloc_counter.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

// The counter must catch what a hot path could do by accident.
TEST(AllocCounter, CatchesNew) {
  gendp::test::AllocCounter counter;
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(counter.allocations(), 1u);
  EXPECT_EQ(*p, 3);
}

TEST(AllocCounter, CatchesVectorGrowthAndStrings) {
  gendp::test::AllocCounter counter;
  std::vector<float> v;
  v.push_back(1.0f);
  std::string s(100, 'x');
  EXPECT_GE(counter.allocations(), 2u);
  EXPECT_EQ(s.size() + v.size(), 101u);
}

TEST(AllocCounter, CatchesAlignedNew) {
  gendp::test::AllocCounter counter;
  struct alignas(128) Big {
    float x[64];
  };
  auto p = std::make_unique<Big>();
  EXPECT_EQ(counter.allocations(), 1u);
  p->x[0] = 1;
}

TEST(AllocCounter, CatchesMallocWhereCounted) {
  if (!gendp::test::counts_malloc()) GTEST_SKIP() << "AddressSanitizer owns malloc here";
  gendp::test::AllocCounter counter;
  void* volatile p = std::malloc(64);
  std::free(p);
  void* volatile q = std::calloc(4, 16);
  std::free(q);
  EXPECT_EQ(counter.allocations(), 2u);
}

TEST(AllocCounter, QuietCodeCountsZero) {
  gendp::test::AllocCounter counter;
  volatile float acc = 0;
  for (int i = 0; i < 1000; ++i) acc = acc + static_cast<float>(i);
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
