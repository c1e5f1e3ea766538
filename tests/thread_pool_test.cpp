#include "platform/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <vector>

#include "core/init_error.h"
#include "tests/support/alloc_counter.h"

namespace gendp {
namespace {

TEST(ChunkRange, CoversRangeContiguouslyAndEvenly) {
  for (std::int64_t n : {1, 7, 64, 1001}) {
    for (int k : {1, 2, 3, 8}) {
      if (k > n) continue;
      std::int64_t expect_begin = 0;
      for (int i = 0; i < k; ++i) {
        std::int64_t b, e;
        chunk_range(n, k, i, &b, &e);
        EXPECT_EQ(b, expect_begin);
        EXPECT_GE(e - b, n / k);
        EXPECT_LE(e - b, n / k + 1);
        expect_begin = e;
      }
      EXPECT_EQ(expect_begin, n);
    }
  }
  EXPECT_EQ(chunk_count(10, 4, 4), 2);
  EXPECT_EQ(chunk_count(0, 4, 1), 0);
  EXPECT_EQ(chunk_count(3, 8, 1), 3);
}

TEST(ThreadPool, EveryIndexRunsExactlyOnceOverManyCalls) {
  ThreadPool pool(3);
  std::vector<int> hits(997, 0);
  for (int call = 0; call < 200; ++call) {
    auto fn = [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t i = b; i < e; ++i) ++hits[i];
    };
    pool.parallel_for(static_cast<std::int64_t>(hits.size()), 16, fn);
  }
  for (int h : hits) ASSERT_EQ(h, 200);
}

// Spinning and blocking waits, and calls that leave some workers without a chunk (they must
// still not run a later call's job twice): every index exactly once per call.
TEST(ThreadPool, ExactlyOnceWithIdleWorkersSpinningOrBlocking) {
  for (int spin_us : {0, 50, 2000}) {
    ThreadPool pool(4, spin_us);
    std::vector<int> hits(64, 0);
    for (int call = 0; call < 3000; ++call) {
      const std::int64_t n = 1 + call % 64;  // 1 .. 4 chunks of >= 16
      auto fn = [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) ++hits[i];
      };
      pool.parallel_for(n, 16, fn);
    }
    for (int i = 0; i < 64; ++i) {
      int expected = 0;
      for (int call = 0; call < 3000; ++call) expected += i < 1 + call % 64 ? 1 : 0;
      ASSERT_EQ(hits[i], expected) << "spin_us " << spin_us << " index " << i;
    }
  }
}

TEST(ThreadPool, UsesSeveralThreadsAndAllocatesNothingPerCall) {
  ThreadPool pool(2);
  std::atomic<int> chunks{0};
  auto fn = [&](std::int64_t, std::int64_t) { chunks.fetch_add(1); };
  pool.parallel_for(100, 1, fn);  // warm-up
  EXPECT_EQ(chunks.load(), 2);
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) pool.parallel_for(100, 1, fn);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(chunks.load(), 2 + 200);
}

TEST(ThreadPool, RejectsZeroThreads) {
  EXPECT_THROW(ThreadPool(0), InitError);
  EXPECT_THROW(ThreadPool(2, -1), InitError);
}

TEST(SerialExecutor, RunsWholeRangeOnce) {
  SerialExecutor ex;
  std::int64_t total = 0;
  auto fn = [&](std::int64_t b, std::int64_t e) { total += e - b; };
  ex.parallel_for(42, 1, fn);
  EXPECT_EQ(total, 42);
}

}  // namespace
}  // namespace gendp
