#pragma once
// Random cameras and poses for kernel tests (deterministic for a seed).
#include <cmath>
#include <random>

#include "kernels/geometry.h"

namespace gendp::test {

// A uniformly random rotation (from a random unit quaternion) and a translation in
// [-t_range, t_range]^3.
inline kernels::Pose random_pose(std::mt19937& rng, float t_range = 0.5f) {
  std::normal_distribution<double> n(0.0, 1.0);
  double q[4];
  double norm = 0;
  for (double& c : q) {
    c = n(rng);
    norm += c * c;
  }
  norm = std::sqrt(norm);
  for (double& c : q) c /= norm;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  kernels::Pose p;
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 9; ++i) p.r[i] = static_cast<float>(r[i]);
  std::uniform_real_distribution<float> t(-t_range, t_range);
  for (float& c : p.t) c = t(rng);
  return p;
}

inline kernels::Intrinsics random_intrinsics(std::mt19937& rng, int width, int height) {
  std::uniform_real_distribution<float> f(0.6f, 1.4f), c(0.4f, 0.6f);
  kernels::Intrinsics k;
  const float size = static_cast<float>(width > height ? width : height);
  k.fx = f(rng) * size;
  k.fy = f(rng) * size;
  k.cx = c(rng) * static_cast<float>(width);
  k.cy = c(rng) * static_cast<float>(height);
  return k;
}

// The inverse of a rigid pose.
inline kernels::Pose inverse(const kernels::Pose& p) {
  kernels::Pose q;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) q.r[i * 3 + j] = p.r[j * 3 + i];
  for (int i = 0; i < 3; ++i) {
    q.t[i] = -(q.r[i * 3 + 0] * p.t[0] + q.r[i * 3 + 1] * p.t[1] + q.r[i * 3 + 2] * p.t[2]);
  }
  return q;
}

}  // namespace gendp::test
