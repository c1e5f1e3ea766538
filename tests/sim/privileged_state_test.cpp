// The twin state a privileged policy is told (sim_bullet/privileged_state.h): recovered from a
// demonstration's provenance, it is exactly what the episode's reset drew.
#include "sim_bullet/privileged_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/init_error.h"
#include "sim_bullet/demo_provenance.h"

namespace gendp::sim {
namespace {

std::string error_of(const std::string& provenance) {
  try {
    randomization_of_provenance(provenance, "data/episode_3.hdf5");
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(PrivilegedState, ProvenanceGivesTheResetsDraw) {
  for (const char* task : {"hang_mug", "insert_pencil"}) {
    for (const char* split : {"train", "test"}) {
      TaskConfig config;
      config.split = split;
      config.fixture = "test";
      // Hang Mug's yaw window on the test split, the full circle on the train split: the
      // provenance tells them apart (demo_provenance's yaw clause).
      config.object_yaw = std::string(split) == "train" ? "full" : "default";
      const std::uint64_t seed = 200017;
      auto t = make_task(task, config);
      t->reset(seed);
      const TaskRandomization want = t->randomization();
      // The rig tag and the twin's other words do not get in the way.
      const std::string p = demo_provenance(task, config, seed, "oracle grasp mode 1", "around");
      const TaskRandomization got = randomization_of_provenance(p, "episode_0.hdf5");
      EXPECT_EQ(got.seed, seed);
      EXPECT_EQ(got.instance, want.instance) << p;
      EXPECT_EQ(got.object_xy, want.object_xy) << p;
      EXPECT_EQ(got.object_yaw, want.object_yaw) << p;
      const auto v = privileged_state(PrivilegedState::kObjectYaw, got);
      ASSERT_EQ(v.size(), 2u);
      EXPECT_FLOAT_EQ(v[0], static_cast<float>(std::cos(want.object_yaw)));
      EXPECT_FLOAT_EQ(v[1], static_cast<float>(std::sin(want.object_yaw)));
    }
  }
  EXPECT_TRUE(privileged_state(PrivilegedState::kNone, TaskRandomization{}).empty());
}

TEST(PrivilegedState, OtherProvenanceIsAnErrorNamingTheFile) {
  for (const std::string& bad :
       {std::string(""), std::string("real robot, 2026-05-01"),
        std::string("twin demonstration: task hang_mug, split train, fixture train; oracle"),
        std::string(
            "twin demonstration: task hang_mug, split train, fixture train, seed 12x; o")}) {
    const std::string m = error_of(bad);
    EXPECT_NE(m.find("data/episode_3.hdf5"), std::string::npos) << bad << " -> " << m;
    EXPECT_NE(m.find("provenance"), std::string::npos) << m;
  }
  const std::string m =
      error_of("twin demonstration: task teapot, split train, fixture train, seed 4; oracle");
  EXPECT_NE(m.find("data/episode_3.hdf5"), std::string::npos) << m;
  EXPECT_NE(m.find("teapot"), std::string::npos) << m;
  EXPECT_NE(error_of("twin demonstration: task hang_mug, split dev, fixture train, seed 4; o")
                .find("split"),
            std::string::npos);
}

}  // namespace
}  // namespace gendp::sim
