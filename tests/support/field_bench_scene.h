#pragma once
// The benchmark / timing scene of the semantic field: 4 views x 240 x 320 (the authors'
// resized size, fx = 300), a table and a box, 2 mm depth noise and a missing reading every
// 37th pixel, random per-surface features of dimension D with per-cell noise, a robot cloud
// of 3000 points and the gripper points of the config.
#include <cmath>
#include <random>
#include <vector>

#include "tests/support/field_frame.h"

namespace gendp::test {

inline FieldScene bench_scene(double shift_x = 0.0, double shift_y = 0.0) {
  FieldScene s;
  s.width = 320;
  s.height = 240;
  s.fx = s.fy = 300;
  s.cx = 159.5;
  s.cy = 119.5;
  s.eyes = {{-0.6, -0.5, 0.35}, {0.6, -0.5, 0.35}, {-0.5, -0.4, 0.8}, {0.5, -0.4, 0.8}};
  s.target = {0.0, 0.1, 0.1};
  s.box = SceneBox{{-0.06 + shift_x, 0.05 + shift_y, 0.03}, {0.06 + shift_x, 0.17 + shift_y, 0.15}};
  return s;
}

inline void make_bench_frame(const FieldScene& scene, const SemanticFieldConfig& config,
                             unsigned seed, SceneFrame* f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 2.0f);
  for (auto& d : f->depth) {
    for (std::size_t i = 0; i < d.size(); ++i) {
      const float mm = d[i] + noise(rng);
      d[i] = (i % 37 == 0 || d[i] == 0 || !(mm > 0) || mm > 60000) ? 0
                                                                   : static_cast<std::uint16_t>(mm);
    }
  }
  std::normal_distribution<float> fnoise(0.0f, 0.1f);
  for (auto& g : f->grids)
    for (float& x : g) x += fnoise(rng);
  // The robot: a vertical column of points above the box (the arm reaching down), and the
  // gripper points around its tip.
  f->robot = Cloud(3000);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float cx = static_cast<float>(scene.box.max[0] + 0.04), cy = 0.1f;
  for (int i = 0; i < 3000; ++i) {
    f->robot.x[i] = cx + 0.03f * (u(rng) - 0.5f);
    f->robot.y[i] = cy + 0.03f * (u(rng) - 0.5f);
    f->robot.z[i] = 0.035f + 0.45f * u(rng);  // down to 5 mm above the table
  }
  f->gripper = Cloud(config.num_gripper_points);
  for (int i = 0; i < config.num_gripper_points; ++i) {
    f->gripper.x[i] = cx + 0.04f * (u(rng) - 0.5f);
    f->gripper.y[i] = cy + 0.02f * (u(rng) - 0.5f);
    f->gripper.z[i] = 0.06f + 0.05f * u(rng);
  }
}

inline SemanticFieldConfig bench_config(const FieldScene& s, int n, int g, int sem, int dim) {
  SemanticFieldConfig c = sem == 1 ? pencil_field_config() : hang_mug_field_config();
  SemanticFieldConfig t = scene_config(s, n, g, sem, dim, 24, 32);
  t.workspace = c.workspace;
  t.candidate_capacity = c.candidate_capacity;
  t.robot_cloud_capacity = c.robot_cloud_capacity;
  return t;
}

}  // namespace gendp::test
