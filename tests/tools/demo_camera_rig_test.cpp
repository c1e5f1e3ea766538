#include "support/demo_camera_rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/init_error.h"
#include "platform/episode_file.h"

namespace gendp::tools {
namespace {

TEST(DemoCameraRig, ReadFromTheProvenance) {
  EXPECT_EQ(camera_rig_of_provenance(""), "");
  EXPECT_EQ(camera_rig_of_provenance("recorded by gendp record"), "");
  EXPECT_EQ(camera_rig_of_provenance("twin demonstration: task hang_mug, split train, fixture "
                                     "train, seed 3; oracle grasp mode 0; twin revision 4, "
                                     "oracle revision 3"),
            "front");
  EXPECT_EQ(camera_rig_of_provenance("twin demonstration: task hang_mug, split train, fixture "
                                     "train, seed 3; oracle grasp mode 0; camera rig around; twin "
                                     "revision 4, oracle revision 3"),
            "around");
  // The takeover provenance ends with it.
  EXPECT_EQ(camera_rig_of_provenance("twin demonstration: task hang_mug, seed 3; policy p drove "
                                     "the arm (recorded from there); camera rig around"),
            "around");
}

TEST(DemoCameraRig, EvalUsesThePolicysRigAndRefusesAnother) {
  EXPECT_EQ(resolve_camera_rig("", "", "p.safetensors"), "front");
  EXPECT_EQ(resolve_camera_rig("", "around", "p.safetensors"), "around");
  EXPECT_EQ(resolve_camera_rig("around", "", "p.safetensors"), "around");
  EXPECT_EQ(resolve_camera_rig("around", "around", "p.safetensors"), "around");
  try {
    resolve_camera_rig("front", "around", "p.safetensors");
    FAIL() << "a rig other than the policy's was accepted";
  } catch (const InitError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("p.safetensors"), std::string::npos) << m;
    EXPECT_NE(m.find("around"), std::string::npos) << m;
  }
}

// A one-frame, one-view episode file whose provenance names `rig` ("" = none).
std::string write_demo(const std::filesystem::path& dir, int seed, const std::string& rig) {
  Episode e;
  e.frames = 1;
  e.height = 2;
  e.width = 2;
  e.arms = 1;
  e.joint_action_dim = 8;
  e.joint_pos_dim = 7;
  e.full_joint_pos_dim = 9;
  e.joint_vel_dim = 7;
  e.ee_vel_dim = 6;
  e.sim = true;
  e.provenance = "twin demonstration: task hang_mug, seed " + std::to_string(seed) +
                 "; oracle grasp mode 0" + (rig.empty() ? "" : "; camera rig " + rig) +
                 "; twin revision 4, oracle revision 3";
  e.cartesian_action.assign(7, 0.0);
  e.joint_action.assign(8, 0.0);
  e.joint_pos.assign(7, 0.0);
  e.full_joint_pos.assign(9, 0.0);
  e.joint_vel.assign(7, 0.0);
  e.ee_pos.assign(7, 0.0);
  e.ee_vel.assign(6, 0.0);
  e.robot_base_pose_in_world.assign(16, 0.0);
  EpisodeView v;
  v.name = "left_bottom_view";
  v.color.assign(12, 0);
  v.depth.assign(4, 500);
  v.intrinsic = {300, 0, 1, 0, 300, 1, 0, 0, 1};
  v.extrinsic = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  e.views.push_back(v);
  const std::string path = episode_path(dir.string(), seed);
  write_episode(path, e);
  return path;
}

TEST(DemoCameraRig, DemonstrationsFromTwoRigsAreAnError) {
  const auto dir = std::filesystem::temp_directory_path() / "gendp_demo_camera_rig_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string a = write_demo(dir, 0, "around"), b = write_demo(dir, 1, "around");
  const std::string c = write_demo(dir, 2, "");
  EXPECT_EQ(demonstrations_camera_rig({a, b}), "around");
  EXPECT_EQ(demonstrations_camera_rig({c}), "front");
  try {
    demonstrations_camera_rig({a, b, c});
    FAIL() << "mixed rigs accepted";
  } catch (const InitError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("episode_0.hdf5"), std::string::npos) << m;
    EXPECT_NE(m.find("episode_2.hdf5' (front)"), std::string::npos) << m;
  }
  std::filesystem::remove_all(dir);
}

TEST(DemoCameraRig, UnreadableEpisodeNamesTheFile) {
  const auto path =
      (std::filesystem::temp_directory_path() / "gendp_no_such_episode.hdf5").string();
  try {
    demonstrations_camera_rig({path});
    FAIL() << "a missing file gave a rig";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("gendp_no_such_episode"), std::string::npos) << e.what();
  }
  EXPECT_EQ(demonstrations_camera_rig({}), "");
}

}  // namespace
}  // namespace gendp::tools
