#include "sim_bullet/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {
namespace {

BodyPose at(double x, double y, double z) {
  BodyPose p;
  p.position = {x, y, z};
  return p;
}

double speed(const std::array<double, 3>& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

TEST(World, DroppedBoxRestsOnTheTableTop) {
  for (double hz : {240.0, 1000.0}) {
    WorldConfig cfg;
    cfg.step_hz = hz;
    World world(cfg);
    const double half = 0.03;
    const BodyId box = world.add_box({half, half, half}, 0.2, at(0.1, -0.05, 0.2));
    world.step_seconds(2.0);
    EXPECT_EQ(world.steps(), static_cast<std::int64_t>(2.0 * hz));
    EXPECT_NEAR(world.time_s(), 2.0, 1e-12);
    const BodyPose p = world.pose(box);
    EXPECT_NEAR(p.position[2], half, 1e-3) << hz << " Hz";
    RecordProperty("rest_z_minus_half_um_" + std::to_string(static_cast<int>(hz)) + "hz",
                   std::to_string((p.position[2] - half) * 1e6));
    EXPECT_NEAR(p.position[0], 0.1, 1e-3);  // dropped straight down, flat: no sliding
    EXPECT_NEAR(p.position[1], -0.05, 1e-3);
    EXPECT_NEAR(std::fabs(p.orientation_xyzw[3]), 1.0, 1e-4);  // still upright
    EXPECT_LT(speed(world.linear_velocity(box)), 1e-2);
  }
}

TEST(World, DroppedSphereRestsOnTheTableTop) {
  World world;
  const BodyId ball = world.add_sphere(0.02, 0.05, at(0.0, 0.0, 0.2));
  world.step_seconds(2.0);
  EXPECT_NEAR(world.pose(ball).position[2], 0.02, 1e-3);
  EXPECT_LT(speed(world.linear_velocity(ball)), 1e-2);
}

// Twin revision 5: an overlap is pushed out in position (split impulse for every penetration),
// not by a contact velocity. With Bullet's default (velocity correction for overlaps under
// 4 cm) a box started 1 cm inside the table left it at 0.5 m/s at 250 Hz (1 m/s at 500 Hz) and
// jumped 4 mm (4 cm) clear of it; a mug the hand pressed into the branch was thrown off the
// tree that way.
TEST(World, OverlapIsPushedOutWithoutAKick) {
  for (double hz : {250.0, 500.0}) {
    WorldConfig cfg;
    cfg.step_hz = hz;
    World world(cfg);
    const double half = 0.03;
    const BodyId box = world.add_box({half, half, half}, 0.25, at(0.0, 0.0, half - 0.01));
    double top = 0.0, fastest = 0.0;
    for (int i = 0; i < static_cast<int>(0.5 * hz); ++i) {
      world.step(1);
      top = std::max(top, world.pose(box).position[2]);
      fastest = std::max(fastest, speed(world.linear_velocity(box)));
    }
    EXPECT_LT(top, half + 0.002) << hz << " Hz";
    EXPECT_LT(fastest, 0.3) << hz << " Hz";
    EXPECT_NEAR(world.pose(box).position[2], half, 1e-3) << hz << " Hz";
  }
}

TEST(World, FreeFallFollowsGravity) {
  World world;
  const BodyId box = world.add_box({0.02, 0.02, 0.02}, 0.1, at(0.0, 0.0, 1.0));
  world.step(24);  // 0.1 s: semi-implicit Euler gives z = 1 - g dt^2 n (n + 1) / 2
  const double dt = 1.0 / 240.0;
  EXPECT_NEAR(world.pose(box).position[2], 1.0 - 9.81 * dt * dt * 24 * 25 / 2, 1e-5);
  EXPECT_NEAR(world.linear_velocity(box)[2], -9.81 * 0.1, 1e-4);
}

void build_and_run(World& w, std::vector<BodyPose>& out) {
  BodyPose tilted = at(0.02, 0.01, 0.15);
  tilted.orientation_xyzw = {0.2, -0.1, 0.05, 0.97};  // normalised by the world
  const BodyId a = w.add_box({0.03, 0.02, 0.015}, 0.3, tilted);
  const BodyId b = w.add_sphere(0.025, 0.1, at(0.03, 0.0, 0.3));
  const BodyId c = w.add_box({0.05, 0.05, 0.01}, 0.5, at(-0.01, 0.02, 0.4));
  for (int k = 0; k < 6; ++k) {
    w.step(80);
    for (BodyId id : {a, b, c}) out.push_back(w.pose(id));
  }
}

TEST(World, IdenticalWorldsGiveBitIdenticalPoses) {
  std::vector<BodyPose> first, second;
  {
    World w1;
    build_and_run(w1, first);
  }
  World w2;
  build_and_run(w2, second);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(std::memcmp(&first[i], &second[i], sizeof(BodyPose)), 0) << i;
  }
  // The scene did something: the bodies collided and moved.
  EXPECT_NE(first.front().position[2], first.back().position[2]);
}

TEST(World, MovedWorldKeepsWorking) {
  World w1;
  const BodyId box = w1.add_box({0.03, 0.03, 0.03}, 0.2, at(0.0, 0.0, 0.2));
  World w2(std::move(w1));
  w2.step_seconds(1.5);
  EXPECT_NEAR(w2.pose(box).position[2], 0.03, 1e-3);
}

void expect_init_error(const WorldConfig& cfg, const std::string& field) {
  try {
    World w(cfg);
    FAIL() << "expected InitError naming " << field;
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(World, InvalidConfigThrowsNamingTheField) {
  for (double hz : {239.9, 120.0, 0.0, -240.0, std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::infinity()}) {
    WorldConfig cfg;
    cfg.step_hz = hz;
    expect_init_error(cfg, "step_hz");
  }
  WorldConfig cfg;
  cfg.table_half_extents[2] = 0.0;
  expect_init_error(cfg, "table_half_extents[2]");
  cfg = {};
  cfg.solver_iterations = 0;
  expect_init_error(cfg, "solver_iterations");
  EXPECT_NO_THROW(World(WorldConfig{}));

  World w;
  EXPECT_THROW(w.add_box({0.1, -0.1, 0.1}, 1.0, {}), InitError);
  EXPECT_THROW(w.add_sphere(0.1, 0.0, {}), InitError);
  BodyPose zero_q;
  zero_q.orientation_xyzw = {0, 0, 0, 0};
  EXPECT_THROW(w.add_sphere(0.1, 1.0, zero_q), InitError);
  EXPECT_THROW(w.pose(0), std::out_of_range);  // the table is not a body you added
  EXPECT_THROW(w.pose(5), std::out_of_range);
}

}  // namespace
}  // namespace gendp::sim
