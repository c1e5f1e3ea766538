#include "platform/clock.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "tests/support/alloc_counter.h"

namespace gendp::platform {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(FakeClock, SleepsJumpAndAdvanceIsMonotonic) {
  FakeClock clock(100);
  EXPECT_EQ(clock.now_ns(), 100);
  clock.sleep_until(50);  // in the past: returns at once
  EXPECT_EQ(clock.now_ns(), 100);
  EXPECT_EQ(clock.sleeps(), 0u);
  clock.sleep_until(1000);
  EXPECT_EQ(clock.now_ns(), 1000);
  EXPECT_EQ(clock.sleeps(), 1u);
  clock.advance(-5);
  EXPECT_EQ(clock.now_ns(), 1000);
  clock.advance(25);
  EXPECT_EQ(clock.now_ns(), 1025);
  clock.set_wake_latency(7);
  clock.sleep_until(2000);
  EXPECT_EQ(clock.now_ns(), 2007);
  clock.sleep_until(2007);  // exactly now: no sleep, no latency
  EXPECT_EQ(clock.now_ns(), 2007);
}

TEST(RateLoop, AbsoluteDeadlinesDoNotDrift) {
  FakeClock clock(5 * kMs);
  RateLoop loop(clock, 10 * kMs);
  std::vector<std::int64_t> deadlines, starts;
  // Each tick costs 3 ms and every wake-up is 0.25 ms late; a relative sleep would drift by
  // 3.25 ms per tick, absolute deadlines do not drift at all.
  clock.set_wake_latency(kMs / 4);
  loop.run(1000, [&](const TickInfo& info) {
    deadlines.push_back(info.deadline_ns);
    starts.push_back(info.start_ns);
    clock.advance(3 * kMs);
  });
  ASSERT_EQ(deadlines.size(), 1000u);
  for (std::size_t k = 0; k < deadlines.size(); ++k) {
    EXPECT_EQ(deadlines[k], 5 * kMs + static_cast<std::int64_t>(k) * 10 * kMs) << k;
    // The first deadline is "now", so it runs without sleeping (no latency).
    EXPECT_EQ(starts[k], deadlines[k] + (k == 0 ? 0 : kMs / 4)) << k;
  }
  const RateLoopStats& s = loop.stats();
  EXPECT_EQ(s.ticks, 1000u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.skipped_deadlines, 0u);
  EXPECT_EQ(s.worst_latency_ns, kMs / 4);
  EXPECT_EQ(s.last_latency_ns, kMs / 4);
  EXPECT_EQ(s.worst_busy_ns, 3 * kMs);
  EXPECT_EQ(loop.next_deadline_ns(), 5 * kMs + 1000 * 10 * kMs);
}

TEST(RateLoop, OverrunsSkipMissedDeadlinesAndKeepTheGrid) {
  FakeClock clock(0);
  RateLoop loop(clock, 10 * kMs, 0);
  std::vector<std::uint64_t> indexes;
  std::vector<std::int64_t> costs = {2 * kMs, 25 * kMs, 1 * kMs, 10 * kMs, 11 * kMs, 0};
  std::size_t call = 0;
  loop.run(costs.size(), [&](const TickInfo& info) {
    indexes.push_back(info.index);
    clock.advance(costs[call++]);
  });
  // tick 0 at 0 ms (2 ms: fine); tick 1 at 10 ms runs 25 ms to 35 ms: overrun, deadlines 20
  // and 30 ms are skipped, next is 40 ms; tick 4 at 40 ms (1 ms); tick 5 at 50 ms runs
  // exactly 10 ms, ending on the next deadline: on time; tick 6 at 60 ms runs 11 ms to
  // 71 ms: overrun, skips 70 ms; tick 8 at 80 ms.
  EXPECT_EQ(indexes, (std::vector<std::uint64_t>{0, 1, 4, 5, 6, 8}));
  const RateLoopStats& s = loop.stats();
  EXPECT_EQ(s.overruns, 2u);
  EXPECT_EQ(s.skipped_deadlines, 3u);
  EXPECT_EQ(s.worst_busy_ns, 25 * kMs);
  EXPECT_EQ(s.worst_latency_ns, 0);
  EXPECT_EQ(loop.next_deadline_ns(), 90 * kMs);
}

TEST(RateLoop, LateStartCountsAsLatency) {
  FakeClock clock(0);
  RateLoop loop(clock, 4 * kMs);
  clock.advance(3 * kMs);  // the first tick is called 3 ms after its deadline
  loop.tick([](const TickInfo&) {});
  EXPECT_EQ(loop.stats().worst_latency_ns, 3 * kMs);
  EXPECT_EQ(loop.stats().overruns, 0u);  // still ended before the next deadline (4 ms)
}

TEST(RateLoop, InvalidPeriodThrowsNamingTheField) {
  FakeClock clock;
  for (std::int64_t bad : {std::int64_t{0}, std::int64_t{-1}, RateLoop::kMaxPeriodNs + 1}) {
    try {
      RateLoop loop(clock, bad);
      FAIL() << "expected InitError for " << bad;
    } catch (const InitError& e) {
      EXPECT_NE(std::string(e.what()).find("period_ns"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(RateLoop(clock, 1));
}

TEST(RateLoop, TicksAllocateNothing) {
  FakeClock clock;
  RateLoop loop(clock, 2 * kMs);
  std::int64_t sum = 0;
  test::AllocCounter counter;
  loop.run(10000, [&](const TickInfo& info) {
    sum += info.deadline_ns;
    clock.advance(kMs);
  });
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(sum, 0);
}

TEST(SteadyClock, MonotonicAndSleepsUntilTheDeadline) {
  SteadyClock clock;
  const std::int64_t t0 = clock.now_ns();
  EXPECT_GT(t0, 0);
  clock.sleep_until(t0 - kMs);  // passed: returns at once
  const std::int64_t deadline = clock.now_ns() + 2 * kMs;
  clock.sleep_until(deadline);
  const std::int64_t t1 = clock.now_ns();
  EXPECT_GE(t1, deadline);
  EXPECT_LT(t1 - deadline, 500 * kMs);  // generous: shared CI machines
  // A short real loop keeps its grid.
  RateLoop loop(clock, kMs);
  loop.run(5, [](const TickInfo&) {});
  EXPECT_EQ(loop.stats().ticks, 5u);
  EXPECT_GE(clock.now_ns(), t1 + 4 * kMs);
}

}  // namespace
}  // namespace gendp::platform
