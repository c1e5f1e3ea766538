#include "core/arena.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>

#include "tests/support/alloc_counter.h"

namespace gendp {
namespace {

bool overlaps_in_memory(const BufferRequest& a, const BufferRequest& b) {
  return a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes;
}
bool overlaps_in_time(const BufferRequest& a, const BufferRequest& b) {
  return a.first_op <= b.last_op && b.first_op <= a.last_op;
}

TEST(ArenaPlan, PersistentPackedInOrderAndAligned) {
  ArenaPlan plan;
  auto a = plan.persistent("a", 10);
  auto b = plan.persistent("b", 100, 16);
  auto c = plan.persistent_array<double>("c", 3);
  plan.freeze();
  EXPECT_EQ(plan.request(a).offset, 0u);
  EXPECT_EQ(plan.request(b).offset, 16u);
  EXPECT_EQ(plan.request(c).offset, 128u);
  EXPECT_EQ(plan.persistent_bytes(), 128u + 24u);
  EXPECT_EQ(plan.scratch_base(), 192u);
}

TEST(ArenaPlan, ScratchWithDisjointLifetimesShareMemory) {
  ArenaPlan plan;
  auto a = plan.scratch("a", 1000, 0, 1);
  auto b = plan.scratch("b", 1000, 2, 3);
  auto c = plan.scratch("c", 500, 1, 2);  // alive with both a and b
  plan.freeze();
  EXPECT_EQ(plan.request(a).offset, plan.request(b).offset);
  EXPECT_GE(plan.request(c).offset, 1000u);
  EXPECT_EQ(plan.scratch_high_water(), 1024u + 500u);
  EXPECT_EQ(plan.scratch_unshared_bytes(), 1024u + 1024u + 500u);
}

TEST(ArenaPlan, RandomPlansNeverOverlapLiveBuffers) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    ArenaPlan plan;
    const int n = 1 + static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) {
      const int first = static_cast<int>(rng() % 20);
      const int last = first + static_cast<int>(rng() % 6);
      const std::size_t align = std::size_t{1} << (rng() % 8);
      plan.scratch(std::to_string(i), rng() % 5000, first, last, align);
    }
    plan.freeze();
    const auto& r = plan.requests();
    std::size_t sum = 0;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(r[i].offset % r[i].align, 0u);
      EXPECT_LE(r[i].offset + r[i].bytes, plan.scratch_high_water());
      sum += r[i].bytes;
      for (int j = i + 1; j < n; ++j) {
        if (r[i].bytes && r[j].bytes && overlaps_in_time(r[i], r[j])) {
          EXPECT_FALSE(overlaps_in_memory(r[i], r[j])) << r[i].name << " vs " << r[j].name;
        }
      }
    }
    EXPECT_LE(plan.scratch_high_water(), plan.scratch_unshared_bytes());
  }
}

TEST(ArenaPlan, RejectsBadRequests) {
  ArenaPlan plan;
  EXPECT_THROW(plan.scratch("backwards", 8, 3, 2), InitError);
  EXPECT_THROW(plan.persistent("odd", 8, 3), InitError);
  plan.freeze();
  EXPECT_THROW(plan.persistent("late", 8), InitError);
}

TEST(Arena, ExactSizeViewsAreAlignedAndDisjoint) {
  ArenaPlan plan;
  auto w = plan.persistent_array<float>("weights", 33);
  auto s = plan.scratch_array<std::int32_t>("scratch", 17, 0, 0);
  Arena arena(plan);
  EXPECT_EQ(arena.capacity(), plan.total_bytes());
  auto wv = arena.view<float>(w);
  auto sv = arena.view<std::int32_t>(s);
  EXPECT_EQ(wv.size(), 33u);
  EXPECT_EQ(sv.size(), 17u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(wv.data()) % kArenaAlignment, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(sv.data()) % kArenaAlignment, 0u);
  EXPECT_GE(reinterpret_cast<std::byte*>(sv.data()), reinterpret_cast<std::byte*>(wv.data() + 33));
  EXPECT_THROW(arena.view<double>(w), InitError);  // 132 B is not a whole number of doubles
}

TEST(Arena, TooSmallNamesRequestRemainingAndTotal) {
  ArenaPlan plan;
  plan.persistent("weights", 1000);
  plan.persistent("big_table", 4000);
  try {
    Arena arena(plan, 2048);
    FAIL() << "expected InitError";
  } catch (const InitError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("big_table"), std::string::npos) << msg;
    EXPECT_NE(msg.find("needs 4000 B"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1024 B remain"), std::string::npos) << msg;  // table starts at 1024
    EXPECT_NE(msg.find("of 2048 B"), std::string::npos) << msg;
  }
}

TEST(Arena, ScratchTooSmallIsAnInitError) {
  ArenaPlan plan;
  plan.persistent("w", 64);
  plan.scratch("activations", 1000, 0, 3);
  EXPECT_THROW(Arena(plan, 512), InitError);
  ArenaPlan plan2;
  plan2.persistent("w", 64);
  plan2.scratch("activations", 1000, 0, 3);
  EXPECT_NO_THROW(Arena(plan2, 64 + 1000));
}

TEST(Arena, ExternalBufferMustBeAligned) {
  alignas(64) static std::byte storage[4096];
  ArenaPlan plan;
  auto h = plan.scratch("x", 100, 0, 0);
  Arena arena(plan, std::span<std::byte>(storage, sizeof storage));
  EXPECT_EQ(arena.data(h), storage + plan.scratch_base());
  ArenaPlan plan2;
  EXPECT_THROW(Arena(plan2, std::span<std::byte>(storage + 1, 100)), InitError);
}

TEST(Arena, ViewsAllocateNothing) {
  ArenaPlan plan;
  auto h = plan.scratch_array<float>("x", 256, 0, 0);
  Arena arena(plan);
  test::AllocCounter counter;
  float sum = 0;
  for (int i = 0; i < 1000; ++i) {
    auto v = arena.view<float>(h);
    v[i % 256] = static_cast<float>(i);
    sum += v[(i * 7) % 256];
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(sum, 0.0f);
}

}  // namespace
}  // namespace gendp
