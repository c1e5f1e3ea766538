#include "sim_bullet/render_jitter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/init_error.h"
#include "core/mesh_file.h"
#include "sim_bullet/object_instance.h"

namespace gendp::sim {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  return std::acos(std::clamp(d / (na * nb), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(RenderJitter, LightingStaysInItsRangesAndIsAFunctionOfTheSeed) {
  const Lighting base;
  const LightingJitter j;
  double max_tilt = 0;
  bool differs = false;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Lighting a = jitter_lighting(base, j, seed), b = jitter_lighting(base, j, seed);
    EXPECT_EQ(a.direction_to_light, b.direction_to_light);
    EXPECT_EQ(a.light_colour, b.light_colour);
    const double tilt = angle_deg(a.direction_to_light, base.direction_to_light);
    EXPECT_LE(tilt, j.direction_deg + 1e-9);
    max_tilt = std::max(max_tilt, tilt);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(a.light_colour[k],
                base.light_colour[k] * (1 - j.intensity) * (1 - j.colour) - 1e-6);
      EXPECT_LE(a.light_colour[k],
                base.light_colour[k] * (1 + j.intensity) * (1 + j.colour) + 1e-6);
      EXPECT_GE(a.ambient[k], 0.0f);
    }
    if (a.light_colour != jitter_lighting(base, j, seed + 1).light_colour) differs = true;
  }
  EXPECT_GT(max_tilt, 0.8 * j.direction_deg);
  EXPECT_TRUE(differs);
  const Lighting same = jitter_lighting(base, LightingJitter{0, 0, 0, 0}, 5);
  EXPECT_EQ(same.light_colour, base.light_colour);
  EXPECT_LT(angle_deg(same.direction_to_light, base.direction_to_light), 1e-9);
}

TEST(RenderJitter, ColourJitterScalesMaterialsWithinTheAmount) {
  TriangleMesh m =
      make_box({0.1, 0.1, 0.1}, 1, Material{{100, 200, 250}, {10, 20, 30}, Pattern::kDots, 0.01f});
  TriangleMesh a = m, b = m;
  jitter_colours(a, 0.2f, 9);
  jitter_colours(b, 0.2f, 9);
  EXPECT_EQ(a.materials[0].base, b.materials[0].base);
  EXPECT_NE(a.materials[0].base, m.materials[0].base);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(a.materials[0].base[k], std::floor(m.materials[0].base[k] * 0.8));
    EXPECT_LE(a.materials[0].base[k], std::min(255.0, std::ceil(m.materials[0].base[k] * 1.2)));
  }
}

TEST(MeshFileImport, RobotLinkMeshesConvertAndFaceOutwards) {
  // The robot's link meshes (assets/robots/panda) through core/mesh_file.h into scene meshes:
  // closed and counter-clockwise from outside, so back-face culling keeps their outsides.
  const std::filesystem::path dir =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
      "assets/robots/panda/meshes";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no robot meshes at " << dir;
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".obj" && ext != ".stl") continue;
    const gendp::TriangleMesh raw = load_mesh_file(entry.path().string());
    const TriangleMesh m = from_mesh_file(raw, kPartRobot, Material{}, entry.path().string());
    EXPECT_EQ(m.triangle_count(), raw.triangles.size());
    EXPECT_GT(mesh_volume(m).volume, 0.0) << entry.path();
    ++checked;
  }
  EXPECT_GT(checked, 0);
  gendp::TriangleMesh bad;
  bad.vertices = {{0, 0, 0}};
  bad.triangles = {{0, 0, 3}};
  EXPECT_THROW(from_mesh_file(bad, 1, Material{}, "bad"), InitError);
}

}  // namespace
}  // namespace gendp::sim
