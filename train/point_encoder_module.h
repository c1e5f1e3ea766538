#pragma once
// GenDP's PointNet2Encoder (spec §4, no BatchNorm) as a libtorch module whose parameter names
// are the authors': sa{1,2,3}.mlp_convs.{j}.{weight,bias} (Conv2d 1×1), fc1.*, fc2.*.
// The FPS and ball-query indices are computed with the runtime's kernels on the (detached)
// xyz -- index selection has no gradient -- and the grouping, MLPs, max-pool and head are
// torch ops, so gradients flow to every weight and to the semantic channels.
#include <torch/torch.h>

#include <vector>

#include "core/policy_config.h"

namespace gendp::train {

class SetAbstractionImpl : public torch::nn::Module {
 public:
  SetAbstractionImpl(int in_channels, const std::vector<int>& mlp);
  // grouped (B, C_in, samples, centroids) -> (B, C_out, centroids): 1×1 conv + ReLU layers,
  // then the max over the samples.
  torch::Tensor forward(torch::Tensor grouped);

  torch::nn::ModuleList mlp_convs{nullptr};

 private:
  std::vector<torch::nn::Conv2d> convs_;
};
TORCH_MODULE(SetAbstraction);

// The sampling/grouping indices of one batch: FPS centroid indices (B, m) and ball-query
// neighbour indices (B, m, nsample), int64; -1 marks a PyTorch3D-padded slot.
struct GroupIndices {
  torch::Tensor centroids;
  torch::Tensor neighbours;
};
// xyz (B, 3, n) float CPU (any strides): the runtime's fps() + ball_query() per batch item.
// centre_points > 0: the centres come from the first centre_points points only
// (PointEncoderConfig::object_centres); the neighbours from all n.
GroupIndices group_indices(const torch::Tensor& xyz, const SetAbstractionConfig& sa,
                           kernels::BallQueryPadding padding, std::int64_t centre_points = 0);

class PointNet2EncoderImpl : public torch::nn::Module {
 public:
  explicit PointNet2EncoderImpl(const PointEncoderConfig& config);
  // fields (B, in_channels, num_points), xyz rows first -> (B, feature_dim()): out_dim, then
  // the pose points' xyz, then the part centroids, then the part direction.
  torch::Tensor forward(torch::Tensor fields);

  const PointEncoderConfig& config() const { return config_; }
  // The head's dropout probability in training mode (0.4 as built, spec §4).
  void set_head_dropout(double p) { drop1->options.p(p); }

  SetAbstraction sa1{nullptr}, sa2{nullptr}, sa3{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::Dropout drop1{nullptr};

 private:
  PointEncoderConfig config_;
  torch::Tensor pose_index_;  // pose_point_index(j) for j < pose_points, built once
};
TORCH_MODULE(PointNet2Encoder);

}  // namespace gendp::train
