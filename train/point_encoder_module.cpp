#include "train/point_encoder_module.h"

#include <cstdint>
#include <vector>

#include "kernels/ball_query.h"
#include "kernels/farthest_point_sampling.h"

namespace gendp::train {
namespace {

// Gathers columns of src (B, C, n) at idx (B, k...) -> (B, C, k...), with -1 indices reading
// column n - 1 (PyTorch3D padding; the xyz of those slots is zeroed by the caller).
torch::Tensor gather_columns(const torch::Tensor& src, const torch::Tensor& idx) {
  const auto B = src.size(0), C = src.size(1), n = src.size(2);
  auto safe = torch::where(idx < 0, torch::full_like(idx, n - 1), idx);
  auto flat = safe.reshape({B, 1, -1}).expand({B, C, safe.numel() / B});
  auto out = torch::gather(src, 2, flat);
  std::vector<std::int64_t> shape{B, C};
  for (std::int64_t d = 1; d < idx.dim(); ++d) shape.push_back(idx.size(d));
  return out.reshape(shape);
}

// [neighbour xyz - centroid xyz, neighbour features] as (B, 3 + F, nsample, m).
torch::Tensor group(const torch::Tensor& xyz, const torch::Tensor& features, const GroupIndices& g,
                    float xyz_scale) {
  auto new_xyz = gather_columns(xyz, g.centroids);  // (B, 3, m)
  auto nb = g.neighbours;                           // (B, m, s)
  auto grouped_xyz = gather_columns(xyz, nb);       // (B, 3, m, s)
  auto pad = (nb < 0).unsqueeze(1);                 // (B, 1, m, s)
  grouped_xyz = torch::where(pad, torch::zeros_like(grouped_xyz), grouped_xyz);
  auto rel = (grouped_xyz - new_xyz.unsqueeze(3)) * xyz_scale;
  torch::Tensor grouped = rel;
  if (features.defined() && features.size(1) > 0) {
    grouped = torch::cat({rel, gather_columns(features, nb)}, 1);
  }
  return grouped.permute({0, 1, 3, 2});  // (B, C, s, m), as GenDP's [B, C+D, nsample, npoint]
}

}  // namespace

SetAbstractionImpl::SetAbstractionImpl(int in_channels, const std::vector<int>& mlp) {
  mlp_convs = register_module("mlp_convs", torch::nn::ModuleList());
  int last = in_channels;
  for (int o : mlp) {
    torch::nn::Conv2d conv(torch::nn::Conv2dOptions(last, o, 1));
    mlp_convs->push_back(conv);
    convs_.push_back(conv);
    last = o;
  }
}

torch::Tensor SetAbstractionImpl::forward(torch::Tensor x) {
  for (auto& conv : convs_) x = torch::relu(conv->forward(x));
  return std::get<0>(torch::max(x, 2));
}

GroupIndices group_indices(const torch::Tensor& xyz_in, const SetAbstractionConfig& sa,
                           kernels::BallQueryPadding padding, std::int64_t centre_points) {
  const auto xyz = xyz_in.detach().to(torch::kFloat).contiguous();
  const auto B = xyz.size(0), n = xyz.size(2);
  const std::int64_t nc = centre_points > 0 ? std::min(centre_points, n) : n;
  const std::int64_t m = sa.npoint, s = sa.nsample;
  auto centroids = torch::empty({B, m}, torch::kInt32);
  auto neighbours = torch::empty({B, m, s}, torch::kInt32);
  std::vector<std::byte> scratch(kernels::fps_scratch_bytes(n) + 64);
  void* aligned = reinterpret_cast<void*>((reinterpret_cast<std::uintptr_t>(scratch.data()) + 63) &
                                          ~std::uintptr_t{63});
  std::vector<float> cxyz(static_cast<std::size_t>(3 * m));
  for (std::int64_t b = 0; b < B; ++b) {
    const float* p = xyz.data_ptr<float>() + b * 3 * n;
    const kernels::PointsView pts{p, p + n, p + 2 * n, n};
    std::int32_t* c = centroids.data_ptr<std::int32_t>() + b * m;
    kernels::fps(kernels::PointsView{p, p + n, p + 2 * n, nc}, m, c, aligned);
    for (std::int64_t g = 0; g < m; ++g) {
      for (int d = 0; d < 3; ++d) cxyz[static_cast<std::size_t>(d * m + g)] = p[d * n + c[g]];
    }
    const kernels::PointsView cen{cxyz.data(), cxyz.data() + m, cxyz.data() + 2 * m, m};
    kernels::ball_query({sa.radius, sa.nsample, padding}, pts, cen,
                        neighbours.data_ptr<std::int32_t>() + b * m * s, nullptr);
  }
  return {centroids.to(torch::kLong), neighbours.to(torch::kLong)};
}

PointNet2EncoderImpl::PointNet2EncoderImpl(const PointEncoderConfig& c) : config_(c) {
  sa1 = register_module("sa1", SetAbstraction(c.in_channels, c.sa1.mlp));
  sa2 = register_module("sa2", SetAbstraction(3 + c.sa1.mlp.back(), c.sa2.mlp));
  sa3 = register_module("sa3", SetAbstraction(3 + c.sa2.mlp.back(), c.sa3_mlp));
  fc1 = register_module("fc1", torch::nn::Linear(c.sa3_mlp.back(), c.head_hidden));
  drop1 = register_module("drop1", torch::nn::Dropout(0.4));
  fc2 = register_module("fc2", torch::nn::Linear(c.head_hidden, c.out_dim));
  std::vector<std::int64_t> idx;
  for (int j = 0; j < c.pose_points; ++j) idx.push_back(c.pose_point_index(j));
  pose_index_ = torch::tensor(idx, torch::kLong);
}

torch::Tensor PointNet2EncoderImpl::forward(torch::Tensor fields) {
  auto xyz = fields.narrow(1, 0, 3);
  torch::Tensor feat;
  if (fields.size(1) > 3) feat = fields.narrow(1, 3, fields.size(1) - 3);

  const GroupIndices g1 = group_indices(xyz, config_.sa1, config_.padding, config_.centre_points());
  auto l1_xyz = gather_columns(xyz, g1.centroids);
  auto l1_points = sa1->forward(group(xyz, feat, g1, config_.xyz_scale));  // (B, C1, m1)

  const GroupIndices g2 = group_indices(l1_xyz, config_.sa2, config_.padding);
  auto l2_xyz = gather_columns(l1_xyz, g2.centroids);
  auto l2_points = sa2->forward(group(l1_xyz, l1_points, g2, config_.xyz_scale));  // (B, C2, m2)

  // Group-all with absolute xyz: (B, 3 + C2, m2, 1), max over the m2 "samples".
  auto all = torch::cat({l2_xyz * config_.xyz_scale, l2_points}, 1).unsqueeze(3);
  auto l3 = sa3->forward(all).squeeze(2);  // (B, C3)
  auto x = drop1->forward(torch::relu(fc1->forward(l3)));
  auto out = fc2->forward(x);
  std::vector<torch::Tensor> parts{out};
  if (config_.pose_points > 0) {
    // Pose points (PointEncoderConfig::pose_points): (B, 3 * K), point 0's x, y, z first.
    auto pose = xyz.index_select(2, pose_index_).transpose(1, 2);
    parts.push_back(pose.reshape({xyz.size(0), -1}) * config_.xyz_scale);
  }
  if (config_.part_centroids) {
    // Part centroids (PointEncoderConfig::part_centroids): (B, 4 * S), channel 0's x, y, z, mass.
    const auto objects = config_.num_points - config_.gripper_points;
    auto w = torch::relu(feat.narrow(2, 0, objects) - config_.part_centroid_floor);  // (B, S, n)
    auto total = w.sum(2, true);                                                     // (B, S, 1)
    auto weighted = torch::matmul(w, xyz.narrow(2, 0, objects).transpose(1, 2));     // (B, S, 3)
    auto mean =
        torch::where(total > 0, weighted / total.clamp_min(1e-30f), torch::zeros_like(weighted)) *
        config_.xyz_scale;
    parts.push_back(torch::cat({mean, total / (total + 1)}, 2).reshape({xyz.size(0), -1}));
    if (config_.part_direction()) {
      // Part direction (PointEncoderConfig::part_direction_from/_to): (B, 2), unit xy.
      auto d = mean.select(1, config_.part_direction_to).narrow(1, 0, 2) -
               mean.select(1, config_.part_direction_from).narrow(1, 0, 2);  // (B, 2)
      auto norm = d.norm(2, 1, true);                                        // (B, 1)
      auto seen = (total.select(1, config_.part_direction_to) > 0) &
                  (total.select(1, config_.part_direction_from) > 0) & (norm > 0);
      parts.push_back(torch::where(seen, d / norm.clamp_min(1e-30f), torch::zeros_like(d)));
    }
  }
  return parts.size() == 1 ? out : torch::cat(parts, 1);
}

}  // namespace gendp::train
