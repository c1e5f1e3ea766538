#pragma once
// A synthetic scene for the semantic field tests, bench and timing program: a table plane
// z = table_z and an axis-aligned box standing on it, seen by V look-at pinhole cameras.
// Depth is ray-cast analytically (uint16 mm, rounded), every pixel gets the label of the
// surface it sees, and feature grids are "painted": each grid cell gets the feature of the
// surface seen through the image pixel that cell maps to (align corners, spec §1.8).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/camera_model.h"

namespace gendp::test {

enum SurfaceLabel : int { kPlane = 0, kBoxTop = 1, kBoxSide = 2, kNothing = 3 };

struct SceneBox {
  double min[3], max[3];
};

struct FieldScene {
  int width = 160, height = 120;
  double fx = 160, fy = 160, cx = 79.5, cy = 59.5;
  double table_z = 0.03;
  SceneBox box{{-0.1, -0.05, 0.03}, {0.1, 0.15, 0.13}};
  std::vector<std::array<double, 3>> eyes = {
      {-0.6, -0.5, 0.45}, {0.6, -0.5, 0.45}, {-0.5, 0.6, 0.8}, {0.5, 0.6, 0.8}};
  std::array<double, 3> target = {0.0, 0.05, 0.05};

  int views() const { return static_cast<int>(eyes.size()); }

  // Camera-to-world rotation columns (x right, y down, z forward: OpenCV) of view v.
  void basis(int v, double xc[3], double yc[3], double zc[3]) const {
    double n = 0;
    for (int a = 0; a < 3; ++a) {
      zc[a] = target[a] - eyes[v][a];
      n += zc[a] * zc[a];
    }
    n = std::sqrt(n);
    for (int a = 0; a < 3; ++a) zc[a] /= n;
    xc[0] = zc[1];
    xc[1] = -zc[0];
    xc[2] = 0;
    const double nx = std::hypot(xc[0], xc[1]);
    xc[0] /= nx;
    xc[1] /= nx;
    yc[0] = zc[1] * xc[2] - zc[2] * xc[1];
    yc[1] = zc[2] * xc[0] - zc[0] * xc[2];
    yc[2] = zc[0] * xc[1] - zc[1] * xc[0];
  }

  Matrix3Rows intrinsic() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }

  // The recorded world-in-camera matrix: [R^T, -R^T eye; 0 0 0 1].
  Matrix4Rows world_in_camera(int v) const {
    double c[3][3];
    basis(v, c[0], c[1], c[2]);
    Matrix4Rows m{};
    for (int i = 0; i < 3; ++i) {
      double t = 0;
      for (int a = 0; a < 3; ++a) {
        m[i * 4 + a] = c[i][a];
        t -= c[i][a] * eyes[v][a];
      }
      m[i * 4 + 3] = t;
    }
    m[15] = 1;
    return m;
  }

  CameraModel camera(int v) const {
    return CameraModel::make("view" + std::to_string(v), intrinsic(), world_in_camera(v), width,
                             height);
  }

  // Nearest hit along eye + t d (d with camera-z 1, so t is the camera depth). Returns
  // the label; *t_hit = 0 when nothing is hit.
  int cast(const double eye[3], const double d[3], double* t_hit) const {
    double best = INFINITY;
    int label = kNothing;
    if (d[2] < 0) {
      const double t = (table_z - eye[2]) / d[2];
      if (t > 0) {
        best = t;
        label = kPlane;
      }
    }
    // Slab test for the box.
    double t0 = -INFINITY, t1 = INFINITY;
    int axis0 = -1;
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(d[a]) < 1e-15) {
        if (eye[a] < box.min[a] || eye[a] > box.max[a]) t0 = INFINITY;
        continue;
      }
      double ta = (box.min[a] - eye[a]) / d[a], tb = (box.max[a] - eye[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      if (ta > t0) {
        t0 = ta;
        axis0 = a;
      }
      t1 = std::min(t1, tb);
    }
    if (t0 <= t1 && t0 > 0 && t0 < best) {
      best = t0;
      label = axis0 == 2 ? kBoxTop : kBoxSide;
    }
    *t_hit = label == kNothing ? 0.0 : best;
    return label;
  }

  // Ray of pixel (u, v) in view vi, camera-z 1, in world coordinates.
  void ray(int vi, double u, double v, double d[3]) const {
    double xc[3], yc[3], zc[3];
    basis(vi, xc, yc, zc);
    const double ru = (u - cx) / fx, rv = (v - cy) / fy;
    for (int a = 0; a < 3; ++a) d[a] = xc[a] * ru + yc[a] * rv + zc[a];
  }

  int label_at(int vi, double u, double v, double* t) const {
    double d[3];
    ray(vi, u, v, d);
    return cast(eyes[vi].data(), d, t);
  }

  // uint16 mm depth of view v (0 where nothing is hit or beyond 65 m).
  std::vector<std::uint16_t> depth(int vi) const {
    std::vector<std::uint16_t> out(static_cast<std::size_t>(width) * height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        double t;
        label_at(vi, x, y, &t);
        const double mm = std::round(t * 1000.0);
        out[y * width + x] = (mm > 0 && mm < 65535) ? static_cast<std::uint16_t>(mm) : 0;
      }
    }
    return out;
  }

  // Painted (gh, gw, dim) grid: cell (gy, gx) gets label_feature[label] (dim floats) of the
  // surface seen through pixel (gx (W-1)/(gw-1), gy (H-1)/(gh-1)).
  std::vector<float> features(int vi, int gh, int gw, int dim,
                              const std::vector<std::vector<float>>& label_feature) const {
    std::vector<float> out(static_cast<std::size_t>(gh) * gw * dim);
    for (int gy = 0; gy < gh; ++gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const double u = gw > 1 ? gx * (width - 1.0) / (gw - 1.0) : 0;
        const double v = gh > 1 ? gy * (height - 1.0) / (gh - 1.0) : 0;
        double t;
        const int l = label_at(vi, u, v, &t);
        std::copy(label_feature[l].begin(), label_feature[l].end(),
                  out.begin() + (static_cast<std::size_t>(gy) * gw + gx) * dim);
      }
    }
    return out;
  }
};

// One-hot features: label l -> e_l in dim >= 4 channels (kNothing -> e_3).
inline std::vector<std::vector<float>> one_hot_labels(int dim) {
  std::vector<std::vector<float>> f(4, std::vector<float>(dim, 0.0f));
  for (int l = 0; l < 4; ++l) f[l][l] = 1.0f;
  return f;
}

// Random label features in dim channels (a fixed seed per label).
inline std::vector<std::vector<float>> random_labels(int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<std::vector<float>> f(4, std::vector<float>(dim));
  for (auto& row : f)
    for (float& x : row) x = n(rng);
  return f;
}

}  // namespace gendp::test
