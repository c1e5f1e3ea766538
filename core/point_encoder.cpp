#include "core/point_encoder.h"

#include <algorithm>
#include <cmath>

#include "core/init_error.h"
#include "kernels/activations.h"
#include "kernels/ball_query.h"
#include "kernels/farthest_point_sampling.h"
#include "kernels/gemm.h"
#include "kernels/group_max.h"
#include "kernels/linear.h"

namespace gendp {
namespace {

namespace k = kernels;

// Gathers `m × s` grouped columns (column g·s + j = neighbour j of centroid g):
// rows 0-2 (neighbour xyz minus centroid xyz) · scale, rows 3.. the neighbour's `f` features
// (feature row r of point i at feat[r·n + i]). A -1 index (PyTorch3D padding) reads xyz 0 and
// the features of point n - 1.
void group(const float* px, const float* py, const float* pz, std::int64_t n, const float* feat,
           int f, const float* cx, const float* cy, const float* cz, std::int64_t m,
           const std::int32_t* gidx, int s, float scale, float* out) {
  const std::size_t cols = static_cast<std::size_t>(m) * static_cast<std::size_t>(s);
  const float* src[3] = {px, py, pz};
  const float* cen[3] = {cx, cy, cz};
  for (int c = 0; c < 3; ++c) {
    float* row = out + static_cast<std::size_t>(c) * cols;
    for (std::int64_t g = 0; g < m; ++g) {
      const float centre = cen[c][g];
      const std::int32_t* idx = gidx + g * s;
      float* dst = row + g * s;
      for (int j = 0; j < s; ++j) {
        const std::int32_t i = idx[j];
        dst[j] = ((i >= 0 ? src[c][i] : 0.0f) - centre) * scale;
      }
    }
  }
  for (int r = 0; r < f; ++r) {
    const float* frow = feat + static_cast<std::size_t>(r) * static_cast<std::size_t>(n);
    float* row = out + static_cast<std::size_t>(3 + r) * cols;
    for (std::size_t p = 0; p < cols; ++p) {
      const std::int32_t i = gidx[p];
      row[p] = frow[i >= 0 ? i : n - 1];
    }
  }
}

void bias_relu(float* y, const float* bias, int rows, std::size_t cols) {
  for (int o = 0; o < rows; ++o) {
    float* row = y + static_cast<std::size_t>(o) * cols;
    const float b = bias[o];
    for (std::size_t j = 0; j < cols; ++j) {
      const float v = row[j] + b;
      row[j] = v > 0.0f ? v : 0.0f;
    }
  }
}

}  // namespace

PointEncoder::PointEncoder(const PointEncoderConfig& config, const PolicyWeights& weights,
                           const std::string& prefix)
    : config_(config) {
  const std::vector<int>* mlps[3] = {&config.sa1.mlp, &config.sa2.mlp, &config.sa3_mlp};
  const int centroids[3] = {config.sa1.npoint, config.sa2.npoint, 1};
  const int samples[3] = {config.sa1.nsample, config.sa2.nsample, config.sa2.npoint};
  int in = config.in_channels;
  for (int l = 0; l < 3; ++l) {
    Level& level = levels_[l];
    level.centroids = centroids[l];
    level.samples = samples[l];
    const std::size_t cols =
        static_cast<std::size_t>(level.centroids) * static_cast<std::size_t>(level.samples);
    max_grouped_ = std::max(max_grouped_, static_cast<std::size_t>(in) * cols);
    int last = in;
    for (std::size_t j = 0; j < mlps[l]->size(); ++j) {
      const std::string p =
          prefix + "sa" + std::to_string(l + 1) + ".mlp_convs." + std::to_string(j);
      Layer layer{weights.data(p + ".weight"), weights.data(p + ".bias"), last, (*mlps[l])[j]};
      level.mlp.push_back(layer);
      max_act_ = std::max(max_act_, static_cast<std::size_t>(layer.out) * cols);
      gemm_scratch_ =
          std::max(gemm_scratch_, k::gemm_scratch_floats(static_cast<std::size_t>(layer.out), cols,
                                                         static_cast<std::size_t>(layer.in)));
      last = layer.out;
    }
    in = 3 + last;
  }
  fc1_ = {weights.data(prefix + "fc1.weight"), weights.data(prefix + "fc1.bias"),
          config.sa3_mlp.back(), config.head_hidden};
  fc2_ = {weights.data(prefix + "fc2.weight"), weights.data(prefix + "fc2.bias"),
          config.head_hidden, config.out_dim};
  for (const Layer* l : {&fc1_, &fc2_}) {
    gemm_scratch_ =
        std::max(gemm_scratch_, k::linear_scratch_floats(1, static_cast<std::size_t>(l->in),
                                                         static_cast<std::size_t>(l->out)));
  }
}

PointEncoder::Plan PointEncoder::plan(ArenaPlan& p, const std::string& tag, int first_op,
                                      int last_op) const {
  const auto& c = config_;
  const auto n1 = static_cast<std::size_t>(c.sa1.npoint),
             n2 = static_cast<std::size_t>(c.sa2.npoint);
  Plan h;
  auto f = [&](const char* name, std::size_t count) {
    return p.scratch_array<float>(tag + name, count, first_op, last_op);
  };
  auto i = [&](const char* name, std::size_t count) {
    return p.scratch_array<std::int32_t>(tag + name, count, first_op, last_op);
  };
  h.fps_scratch =
      p.scratch(tag + "fps_scratch",
                std::max(k::fps_scratch_bytes(c.num_points), k::fps_scratch_bytes(c.sa1.npoint)),
                first_op, last_op);
  h.idx1 = i("sa1_centroid_idx", n1);
  h.xyz1 = f("sa1_xyz", 3 * n1);
  h.group_idx1 = i("sa1_group_idx", n1 * static_cast<std::size_t>(c.sa1.nsample));
  h.idx2 = i("sa2_centroid_idx", n2);
  h.xyz2 = f("sa2_xyz", 3 * n2);
  h.group_idx2 = i("sa2_group_idx", n2 * static_cast<std::size_t>(c.sa2.nsample));
  h.grouped = f("grouped", max_grouped_);
  h.act_a = f("act_a", max_act_);
  h.act_b = f("act_b", max_act_);
  h.points1 = f("sa1_features", static_cast<std::size_t>(c.sa1.mlp.back()) * n1);
  h.points2 = f("sa2_features", static_cast<std::size_t>(c.sa2.mlp.back()) * n2);
  h.pooled3 = f("sa3_features", static_cast<std::size_t>(c.sa3_mlp.back()));
  h.hidden = f("head_hidden", static_cast<std::size_t>(c.head_hidden));
  h.gemm_scratch = f("gemm_scratch", std::max<std::size_t>(gemm_scratch_, 1));
  return h;
}

PointEncoder::FrameBuffers PointEncoder::bind(const Arena& a, const Plan& h) const {
  FrameBuffers b;
  b.fps_scratch = a.data(h.fps_scratch);
  b.idx1 = a.view<std::int32_t>(h.idx1).data();
  b.group_idx1 = a.view<std::int32_t>(h.group_idx1).data();
  b.idx2 = a.view<std::int32_t>(h.idx2).data();
  b.group_idx2 = a.view<std::int32_t>(h.group_idx2).data();
  b.xyz1 = a.view<float>(h.xyz1).data();
  b.xyz2 = a.view<float>(h.xyz2).data();
  b.grouped = a.view<float>(h.grouped).data();
  b.act_a = a.view<float>(h.act_a).data();
  b.act_b = a.view<float>(h.act_b).data();
  b.points1 = a.view<float>(h.points1).data();
  b.points2 = a.view<float>(h.points2).data();
  b.pooled3 = a.view<float>(h.pooled3).data();
  b.hidden = a.view<float>(h.hidden).data();
  b.gemm_scratch = a.view<float>(h.gemm_scratch);
  return b;
}

float* PointEncoder::run_mlp(const Level& level, std::size_t cols, const FrameBuffers& b) const {
  const float* x = b.grouped;
  float* y = b.act_a;
  for (const Layer& l : level.mlp) {
    k::GemmArgs g;
    g.m = static_cast<std::size_t>(l.out);
    g.n = cols;
    g.k = static_cast<std::size_t>(l.in);
    g.a = l.w;
    g.lda = g.k;
    g.b = x;
    g.ldb = cols;
    g.c = y;
    g.ldc = cols;
    k::gemm(g, b.gemm_scratch);
    bias_relu(y, l.b, l.out, cols);
    x = y;
    y = (y == b.act_a) ? b.act_b : b.act_a;
  }
  return const_cast<float*>(x);
}

void PointEncoder::encode(const float* field, const FrameBuffers& b, float* out) const {
  const auto& c = config_;
  const std::int64_t n = c.num_points;
  const float* fx = field;
  const float* fy = field + n;
  const float* fz = field + 2 * n;

  // SA1 on the field.
  const std::int64_t m1 = c.sa1.npoint;
  // Centres from the first centre_points() (object_centres: not the gripper block), groups
  // from all n.
  k::fps(k::PointsView{fx, fy, fz, c.centre_points()}, m1, b.idx1, b.fps_scratch);
  for (std::int64_t g = 0; g < m1; ++g) {
    b.xyz1[g] = fx[b.idx1[g]];
    b.xyz1[m1 + g] = fy[b.idx1[g]];
    b.xyz1[2 * m1 + g] = fz[b.idx1[g]];
  }
  const k::PointsView c1{b.xyz1, b.xyz1 + m1, b.xyz1 + 2 * m1, m1};
  k::ball_query({c.sa1.radius, c.sa1.nsample, c.padding}, k::PointsView{fx, fy, fz, n}, c1,
                b.group_idx1, nullptr);
  group(fx, fy, fz, n, field + 3 * n, c.in_channels - 3, c1.x, c1.y, c1.z, m1, b.group_idx1,
        c.sa1.nsample, c.xyz_scale, b.grouped);
  const Level& l1 = levels_[0];
  const std::size_t cols1 = static_cast<std::size_t>(m1) * static_cast<std::size_t>(l1.samples);
  k::group_max(static_cast<std::size_t>(l1.mlp.back().out), static_cast<std::size_t>(m1),
               static_cast<std::size_t>(l1.samples), run_mlp(l1, cols1, b), b.points1);

  // SA2 on SA1's centroids.
  const std::int64_t m2 = c.sa2.npoint;
  k::fps(c1, m2, b.idx2, b.fps_scratch);
  for (std::int64_t g = 0; g < m2; ++g) {
    b.xyz2[g] = c1.x[b.idx2[g]];
    b.xyz2[m2 + g] = c1.y[b.idx2[g]];
    b.xyz2[2 * m2 + g] = c1.z[b.idx2[g]];
  }
  const k::PointsView c2{b.xyz2, b.xyz2 + m2, b.xyz2 + 2 * m2, m2};
  k::ball_query({c.sa2.radius, c.sa2.nsample, c.padding}, c1, c2, b.group_idx2, nullptr);
  group(c1.x, c1.y, c1.z, m1, b.points1, l1.mlp.back().out, c2.x, c2.y, c2.z, m2, b.group_idx2,
        c.sa2.nsample, c.xyz_scale, b.grouped);
  const Level& l2 = levels_[1];
  const std::size_t cols2 = static_cast<std::size_t>(m2) * static_cast<std::size_t>(l2.samples);
  k::group_max(static_cast<std::size_t>(l2.mlp.back().out), static_cast<std::size_t>(m2),
               static_cast<std::size_t>(l2.samples), run_mlp(l2, cols2, b), b.points2);

  // SA3: group-all over SA2's centroids with absolute xyz.
  const std::size_t f2 = static_cast<std::size_t>(l2.mlp.back().out);
  const std::size_t cols3 = static_cast<std::size_t>(m2);
  for (std::size_t i = 0; i < 3 * cols3; ++i) b.grouped[i] = b.xyz2[i] * c.xyz_scale;
  std::copy(b.points2, b.points2 + f2 * cols3, b.grouped + 3 * cols3);
  const Level& l3 = levels_[2];
  k::group_max(static_cast<std::size_t>(l3.mlp.back().out), 1, cols3, run_mlp(l3, cols3, b),
               b.pooled3);

  // Head.
  k::linear(1, static_cast<std::size_t>(fc1_.in), static_cast<std::size_t>(fc1_.out), b.pooled3,
            fc1_.w, fc1_.b, b.hidden, b.gemm_scratch);
  k::relu_inplace(b.hidden, static_cast<std::size_t>(fc1_.out));
  k::linear(1, static_cast<std::size_t>(fc2_.in), static_cast<std::size_t>(fc2_.out), b.hidden,
            fc2_.w, fc2_.b, out, b.gemm_scratch);

  // Pose points (PointEncoderConfig::pose_points): the gripper's own xyz, exactly.
  float* pose = out + c.out_dim;
  for (int j = 0; j < c.pose_points; ++j) {
    const auto i = static_cast<std::size_t>(c.pose_point_index(j));
    for (std::size_t d = 0; d < 3; ++d) {
      pose[3 * j + d] = field[d * static_cast<std::size_t>(n) + i] * c.xyz_scale;
    }
  }

  // Part centroids (PointEncoderConfig::part_centroids): where each semantic channel is.
  if (c.part_centroids) {
    float* parts = pose + 3 * c.pose_points;
    const std::int64_t objects = n - c.gripper_points;
    for (int s = 0; s < c.semantic_channels(); ++s) {
      const float* ch = field + (3 + s) * n;
      double w = 0, sx = 0, sy = 0, sz = 0;
      for (std::int64_t i = 0; i < objects; ++i) {
        const double wi = std::max(0.0, static_cast<double>(ch[i]) - c.part_centroid_floor);
        w += wi;
        sx += wi * fx[i];
        sy += wi * fy[i];
        sz += wi * fz[i];
      }
      const double inv = w > 0 ? static_cast<double>(c.xyz_scale) / w : 0.0;
      parts[4 * s] = static_cast<float>(sx * inv);
      parts[4 * s + 1] = static_cast<float>(sy * inv);
      parts[4 * s + 2] = static_cast<float>(sz * inv);
      parts[4 * s + 3] = static_cast<float>(w / (w + 1.0));
    }
    // Part direction (PointEncoderConfig::part_direction_from/_to): the unit xy vector between
    // two of those centroids, scale-free, so read off the scaled means just written.
    if (c.part_direction()) {
      float* dir = parts + c.part_centroid_dim();
      const float* from = parts + 4 * c.part_direction_from;
      const float* to = parts + 4 * c.part_direction_to;
      const double dx = static_cast<double>(to[0]) - from[0];
      const double dy = static_cast<double>(to[1]) - from[1];
      const double norm = std::sqrt(dx * dx + dy * dy);
      const bool seen = from[3] > 0 && to[3] > 0 && norm > 0;
      dir[0] = seen ? static_cast<float>(dx / norm) : 0.0f;
      dir[1] = seen ? static_cast<float>(dy / norm) : 0.0f;
    }
  }
}

double PointEncoder::flops() const {
  double f = 0;
  for (const Level& l : levels_) {
    const double cols = static_cast<double>(l.centroids) * l.samples;
    for (const Layer& layer : l.mlp) f += 2.0 * layer.in * layer.out * cols;
  }
  f += 2.0 * fc1_.in * fc1_.out + 2.0 * fc2_.in * fc2_.out;
  return f;
}

}  // namespace gendp
