// The semantic field builder against an independent reference of the whole pipeline
// (spec §1) written here with plain loops in double precision: back-projection, crop,
// voxel means, robot exclusion, capacity stride, surface filter, FPS, field evaluation and
// clamped cosine channels. They must agree within 1e-5.
//
// Float and double can legitimately take different discrete decisions when a value sits
// within rounding of a threshold (a voxel or pixel boundary, the crop, the radius, the
// surface threshold, an FPS near-tie). The reference flags such ill-conditioned frames and
// the test moves to the next frame of a fixed sequence (depth noise seed and grid anchor),
// so what is compared is always well defined; it asserts that a frame was found quickly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "core/semantic_field.h"
#include "tests/support/field_frame.h"
#include "tests/support/field_scene.h"

namespace gendp {
namespace {

struct Reference {
  bool ambiguous = false;
  const char* why = "";
  std::int64_t backprojected = 0, voxels = 0, after_robot = 0, candidates = 0, surface = 0;
  std::vector<double> out, distance, feature;
  std::vector<int> valid;
};

struct P3 {
  double x, y, z;
};

class ReferencePipeline {
 public:
  ReferencePipeline(const test::FieldScene& s, const SemanticFieldConfig& c, test::SceneFrame& f,
                    const std::vector<float>& refs)
      : s_(s), c_(c), f_(f), refs_(refs) {}

  Reference run() {
    r_.out.assign(static_cast<std::size_t>(c_.output_channels()) * c_.num_points, 0.0);
    std::vector<P3> cloud = backproject();
    std::vector<P3> vox = voxelize(cloud);
    std::vector<P3> cand = exclude_robot(vox);
    if (static_cast<std::int64_t>(cand.size()) > c_.candidate_capacity) {
      std::vector<P3> kept;
      const std::int64_t m = static_cast<std::int64_t>(cand.size()), cap = c_.candidate_capacity;
      for (std::int64_t i = 0; i < cap; ++i) kept.push_back(cand[i * m / cap]);
      cand = kept;
    }
    r_.candidates = static_cast<std::int64_t>(cand.size());
    std::vector<P3> surf;
    for (const P3& p : cand) {
      const Eval e = evaluate(p, false);
      if (std::fabs(std::fabs(e.distance) - c_.surface_threshold) < 1e-6) flag("surface threshold");
      if (std::fabs(e.distance) < c_.surface_threshold) surf.push_back(p);
    }
    r_.surface = static_cast<std::int64_t>(surf.size());
    const int k = c_.num_object_points(), n = c_.num_points;
    if (r_.surface < k) flag("fewer surface points than N - N_gripper");
    if (r_.ambiguous) return r_;
    std::vector<P3> pts = fps(surf, k);
    for (int g = 0; g < c_.num_gripper_points; ++g) {
      pts.push_back({f_.gripper.x[g], f_.gripper.y[g], f_.gripper.z[g]});
    }
    r_.distance.resize(n);
    r_.valid.resize(n);
    r_.feature.assign(static_cast<std::size_t>(n) * c_.feature_dim, 0.0);
    for (int i = 0; i < n; ++i) {
      const Eval e = evaluate(pts[i], true);
      r_.out[i] = pts[i].x;
      r_.out[n + i] = pts[i].y;
      r_.out[2 * n + i] = pts[i].z;
      r_.distance[i] = e.distance;
      r_.valid[i] = e.valid;
      for (int d = 0; d < c_.feature_dim; ++d) r_.feature[i * c_.feature_dim + d] = e.feature[d];
      for (int sidx = 0; sidx < c_.num_semantic; ++sidx) {
        double ff = 0, rr = 0, fr = 0;
        for (int d = 0; d < c_.feature_dim; ++d) {
          const double a = e.feature[d], b = refs_[sidx * c_.feature_dim + d];
          ff += a * a;
          rr += b * b;
          fr += a * b;
        }
        double cs = fr / (std::max(std::sqrt(ff), 1e-8) * std::max(std::sqrt(rr), 1e-8));
        if (std::isnan(cs)) cs = 0;
        r_.out[(3 + sidx) * n + i] = std::min(std::max(cs, 0.0), 1.0);
      }
    }
    return r_;
  }

 private:
  void flag(const char* why) {
    if (!r_.ambiguous) r_.why = why;
    r_.ambiguous = true;
  }

  // Camera -> world of view v: the inverse of the recorded world-in-camera matrix.
  void cam_to_world(int v, double r[9], double t[3]) const {
    const Matrix4Rows m = s_.world_in_camera(v);
    for (int i = 0; i < 3; ++i) {
      t[i] = 0;
      for (int j = 0; j < 3; ++j) r[i * 3 + j] = m[j * 4 + i];
      for (int a = 0; a < 3; ++a) t[i] -= m[a * 4 + i] * m[a * 4 + 3];
    }
  }

  std::vector<P3> backproject() {
    std::vector<P3> cloud;
    for (int v = 0; v < s_.views(); ++v) {
      double r[9], t[3];
      cam_to_world(v, r, t);
      for (int py = 0; py < s_.height; ++py) {
        for (int px = 0; px < s_.width; ++px) {
          const int d = f_.depth[v][py * s_.width + px];
          if (d == 0) continue;
          const double z = d * 0.001;
          const double c[3] = {(px - s_.cx) * z / s_.fx, (py - s_.cy) * z / s_.fy, z};
          double w[3];
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            w[a] = r[a * 3] * c[0] + r[a * 3 + 1] * c[1] + r[a * 3 + 2] * c[2] + t[a];
            if (std::fabs(w[a] - c_.workspace.min[a]) < 1e-6 ||
                std::fabs(w[a] - c_.workspace.max[a]) < 1e-6) {
              flag("crop boundary");
            }
            inside = inside && w[a] >= c_.workspace.min[a] && w[a] <= c_.workspace.max[a];
          }
          if (inside) cloud.push_back({w[0], w[1], w[2]});
        }
      }
    }
    r_.backprojected = static_cast<std::int64_t>(cloud.size());
    return cloud;
  }

  std::vector<P3> voxelize(const std::vector<P3>& cloud) {
    const double vs = c_.voxel_size;
    std::int64_t dims[3];
    for (int a = 0; a < 3; ++a) {
      dims[a] =
          static_cast<std::int64_t>(std::floor((c_.workspace.max[a] - c_.workspace.min[a]) / vs)) +
          1;
    }
    std::map<std::int64_t, std::pair<P3, int>> cells;
    for (const P3& p : cloud) {
      const double q[3] = {p.x, p.y, p.z};
      std::int64_t idx[3];
      for (int a = 0; a < 3; ++a) {
        const double g = (q[a] - c_.workspace.min[a]) / vs;
        if (std::fabs(g - std::round(g)) < 5e-7 / vs) flag("voxel boundary");
        idx[a] = static_cast<std::int64_t>(std::floor(g));
      }
      auto& cell = cells[idx[0] + dims[0] * (idx[1] + dims[1] * idx[2])];
      cell.first.x += p.x;
      cell.first.y += p.y;
      cell.first.z += p.z;
      ++cell.second;
    }
    std::vector<P3> out;
    for (const auto& [key, cell] : cells) {
      out.push_back(
          {cell.first.x / cell.second, cell.first.y / cell.second, cell.first.z / cell.second});
    }
    r_.voxels = static_cast<std::int64_t>(out.size());
    return out;
  }

  std::vector<P3> exclude_robot(const std::vector<P3>& pts) {
    std::vector<P3> out;
    const double rad = c_.robot_exclusion_radius;
    for (const P3& p : pts) {
      bool near = false;
      for (std::int64_t j = 0; j < f_.robot.view().n; ++j) {
        const double dx = p.x - f_.robot.x[j], dy = p.y - f_.robot.y[j], dz = p.z - f_.robot.z[j];
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (std::fabs(d - rad) < 1e-6) flag("robot radius");
        near = near || d < rad;
      }
      if (!near) out.push_back(p);
    }
    r_.after_robot = static_cast<std::int64_t>(out.size());
    return out;
  }

  struct Eval {
    double distance = 1e3;
    int valid = 0;
    std::vector<double> feature;
  };

  Eval evaluate(const P3& p, bool features) {
    const double mu = c_.mu;
    Eval e;
    e.feature.assign(c_.feature_dim, 0.0);
    double dsum = 0;
    std::vector<double> acc(c_.feature_dim, 0.0);
    for (int v = 0; v < s_.views(); ++v) {
      const Matrix4Rows m = s_.world_in_camera(v);
      double c[3];
      for (int i = 0; i < 3; ++i)
        c[i] = m[i * 4] * p.x + m[i * 4 + 1] * p.y + m[i * 4 + 2] * p.z + m[i * 4 + 3];
      if (c[2] <= 0) continue;
      const double u = s_.fx * c[0] / c[2] + s_.cx, vv = s_.fy * c[1] / c[2] + s_.cy;
      const auto depth_at = [&](double fu, double fv) -> double {
        const double iu = std::floor(fu), iv = std::floor(fv);
        if (iu < 0 || iv < 0 || iu >= s_.width || iv >= s_.height) return 0.0;
        return f_.depth[v][static_cast<int>(iv) * s_.width + static_cast<int>(iu)] * 0.001;
      };
      const double dpix = depth_at(u + 0.5, vv + 0.5);
      // Near a pixel boundary the neighbour's depth would count in float: flag if it differs.
      for (const double du : {-1e-4, 1e-4}) {
        if (depth_at(u + 0.5 + du, vv + 0.5) != dpix || depth_at(u + 0.5, vv + 0.5 + du) != dpix) {
          flag("nearest-pixel boundary");
        }
      }
      const double dist = dpix - c[2];
      if (dpix > 0 && std::fabs(dist + mu) < 1e-6) flag("validity threshold");
      if (!(dpix > 0 && dist > -mu)) continue;
      ++e.valid;
      dsum += std::min(std::max(dist, -mu), mu);
      if (!features) continue;
      const double w = std::exp(std::min(mu - std::fabs(dist), 0.0) / mu);
      // Bilinear, align corners, zero outside.
      const int gh = c_.grid_h, gw = c_.grid_w, D = c_.feature_dim;
      const double gx = u * (gw - 1) / (s_.width - 1.0), gy = vv * (gh - 1) / (s_.height - 1.0);
      const double x0 = std::floor(gx), y0 = std::floor(gy);
      for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 2; ++i) {
          const int xi = static_cast<int>(x0) + i, yj = static_cast<int>(y0) + j;
          if (xi < 0 || yj < 0 || xi >= gw || yj >= gh) continue;
          const double wc = (i ? gx - x0 : 1 - (gx - x0)) * (j ? gy - y0 : 1 - (gy - y0));
          for (int d = 0; d < D; ++d) acc[d] += w * wc * f_.grids[v][(yj * gw + xi) * D + d];
        }
      }
    }
    if (e.valid > 0) {
      e.distance = dsum / (e.valid + 1e-6);
      for (int d = 0; d < c_.feature_dim; ++d) e.feature[d] = acc[d] / (e.valid + 1e-6);
    }
    return e;
  }

  std::vector<P3> fps(const std::vector<P3>& pts, int k) {
    std::vector<double> best(pts.size(), INFINITY);
    std::vector<P3> out;
    std::size_t cur = 0;
    for (int it = 0; it < k; ++it) {
      out.push_back(pts[cur]);
      double top = -1, second = -1;
      std::size_t arg = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const double dx = pts[i].x - pts[cur].x, dy = pts[i].y - pts[cur].y,
                     dz = pts[i].z - pts[cur].z;
        best[i] = std::min(best[i], dx * dx + dy * dy + dz * dz);
        if (best[i] > top) {
          second = top;
          top = best[i];
          arg = i;
        } else if (best[i] > second) {
          second = best[i];
        }
      }
      if (it + 1 < k && top - second < 1e-5 * top) flag("FPS near-tie");
      cur = arg;
    }
    return out;
  }

  const test::FieldScene& s_;
  const SemanticFieldConfig& c_;
  test::SceneFrame& f_;
  const std::vector<float>& refs_;
  Reference r_;
};

TEST(SemanticFieldReference, MatchesDoublePrecisionPlainLoopsWithin1e5) {
  test::FieldScene scene;
  scene.width = 48;
  scene.height = 36;
  scene.fx = scene.fy = 48;
  scene.cx = 23.5;
  scene.cy = 17.5;
  const int dim = 8, gh = 6, gw = 8, n = 120, g = 6, sem = 2;
  const auto labels = test::random_labels(dim, 17);
  std::vector<float> refs(labels[0].begin(), labels[0].end());
  refs.insert(refs.end(), labels[1].begin(), labels[1].end());
  int tried = 0;
  bool compared = false;
  std::vector<const char*> reasons;
  for (int attempt = 0; attempt < 60 && !compared; ++attempt) {
    ++tried;
    SemanticFieldConfig c = test::scene_config(scene, n, g, sem, dim, gh, gw);
    c.voxel_size = 0.02f;
    // The table (z = 0.03) and the box top (0.13) sit mid-voxel; x and y anchors move per
    // attempt.
    c.workspace.min[2] = 0.0f;
    c.workspace.min[0] -= 0.00037f * attempt;
    c.workspace.min[1] -= 0.00053f * attempt;
    test::SceneFrame frame(scene, gh, gw, dim, labels);
    std::mt19937 rng(100 + attempt);
    for (auto& d : frame.depth) {
      for (auto& x : d) {
        if (x > 0) x = static_cast<std::uint16_t>(x + rng() % 7 - 3);
      }
    }
    // Per-cell feature noise so the bilinear blend is exercised off the painted values.
    std::normal_distribution<float> fn(0.0f, 0.2f);
    for (auto& grid : frame.grids)
      for (float& x : grid) x += fn(rng);
    frame.robot = test::Cloud(20);
    for (int i = 0; i < 20; ++i) {
      frame.robot.x[i] = 0.2f + 0.01f * (i % 5);
      frame.robot.y[i] = -0.1f + 0.01f * (i / 5);
      frame.robot.z[i] = 0.04f;
    }
    frame.gripper = test::Cloud(g);
    for (int i = 0; i < g; ++i) {
      frame.gripper.x[i] = -0.15f + 0.05f * i;
      frame.gripper.y[i] = 0.2f;
      frame.gripper.z[i] = 0.05f + 0.01f * i;
    }
    // First the reference without a capacity limit, to place the limit below its count.
    Reference probe = ReferencePipeline(scene, c, frame, refs).run();
    if (probe.ambiguous) {
      reasons.push_back(probe.why);
      continue;
    }
    c.candidate_capacity = std::max<std::int64_t>(n, probe.after_robot * 9 / 10);
    const Reference ref = ReferencePipeline(scene, c, frame, refs).run();
    if (ref.ambiguous) {
      reasons.push_back(ref.why);
      continue;
    }
    SemanticField field(c, refs);
    ASSERT_TRUE(field.step(frame.frame()).ok());
    const SemanticFieldStats& st = field.stats();
    EXPECT_EQ(st.backprojected, ref.backprojected);
    EXPECT_EQ(st.voxels, ref.voxels);
    EXPECT_EQ(st.after_robot, ref.after_robot);
    EXPECT_LT(st.after_robot, st.voxels);  // the robot removed something
    EXPECT_EQ(st.candidates, ref.candidates);
    EXPECT_EQ(st.frames_over_capacity, 1);
    EXPECT_EQ(st.surface, ref.surface);
    const auto out = field.output();
    ASSERT_EQ(out.size(), ref.out.size());
    double worst = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_NEAR(out[i], ref.out[i], 1e-5) << "output " << i / n << ", point " << i % n;
      worst = std::max(worst, std::fabs(out[i] - ref.out[i]));
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(field.valid_views()[i], ref.valid[i]) << i;
      EXPECT_NEAR(field.distances()[i], ref.distance[i], 1e-5) << i;
      for (int d = 0; d < dim; ++d) {
        EXPECT_NEAR(field.features()[i * dim + d], ref.feature[i * dim + d], 1e-5) << i;
      }
    }
    // The semantic channels are not trivially 0 or 1 here.
    int interior = 0;
    for (int i = 3 * n; i < 5 * n; ++i) interior += out[i] > 0.05f && out[i] < 0.95f;
    EXPECT_GT(interior, n / 4);
    std::printf("compared frame %d: %lld surface points, worst |diff| %.3g\n", attempt,
                static_cast<long long>(st.surface), worst);
    compared = true;
  }
  for (const char* r : reasons) std::printf("skipped an ill-conditioned frame: %s\n", r);
  EXPECT_TRUE(compared) << "no well-conditioned frame in " << tried << " tries";
}

}  // namespace
}  // namespace gendp
