#pragma once
// Paths of the repository's robot assets for tests (located from this header's own path, so
// the tests run from any working directory), and the Panda's reference configurations.
#include <array>
#include <string>

namespace gendp::test {

inline std::string repo_root() {
  std::string here = __FILE__;  // <root>/tests/support/robot_test_assets.h
  for (int i = 0; i < 3; ++i) here = here.substr(0, here.find_last_of('/'));
  return here;
}

inline std::string panda_urdf_path() {
  return repo_root() + "/assets/robots/panda/panda.urdf";
}
inline std::string panda_mesh_path(const std::string& file) {
  return repo_root() + "/assets/robots/panda/meshes/" + file;
}

// Franka's "ready" pose (arm) with the gripper half open: 8 positions in model order.
inline constexpr std::array<double, 8> kPandaReady = {0.0, -0.785398, 0.0,      -2.356194,
                                                      0.0, 1.570796,  0.785398, 0.02};

}  // namespace gendp::test
