#pragma once
// GenDP's PointNet++ observation encoder without BatchNorm (spec §4), for one field frame:
//   SA1  FPS (start at index 0) to sa1.npoint centroids, ball query (radius, nsample, the
//        configured padding), group [neighbour xyz - centroid xyz, neighbour features], MLP of
//        1×1 convs + ReLU, max over the neighbours;
//   SA2  the same on SA1's centroids and features;
//   SA3  group-all: [absolute xyz, features] of SA2's centroids, MLP, max over all;
//   head fc1 -> ReLU -> (Dropout, training only) -> fc2.
// Padding kMinusOne reproduces PyTorch3D's ball query as GenDP uses it: a padded slot's
// grouped xyz is 0 (so its relative xyz is -centroid) and its features are those of the
// cloud's last point (index -1).
//
// Each 1×1-conv layer is one GEMM, Y (Cout × P) = W (Cout × Cin) · X (Cin × P) with P =
// centroids · neighbours, then bias + ReLU in one pass. All memory is a FrameBuffers set
// planned into the caller's ArenaPlan; encode() allocates nothing and runs on the calling
// thread (the policy encodes frames in parallel, one buffer set per worker).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/policy_config.h"
#include "core/policy_weights.h"

namespace gendp {

class PointEncoder {
 public:
  struct Layer {
    const float* w = nullptr;  // (out × in)
    const float* b = nullptr;
    int in = 0, out = 0;
  };
  // Handles of one frame's buffers in an ArenaPlan.
  struct Plan {
    BufferHandle fps_scratch, idx1, xyz1, group_idx1, idx2, xyz2, group_idx2, grouped, act_a, act_b,
        points1, points2, pooled3, hidden, gemm_scratch;
  };
  // Views of one frame's buffers in an Arena.
  struct FrameBuffers {
    void* fps_scratch = nullptr;
    std::int32_t *idx1 = nullptr, *group_idx1 = nullptr, *idx2 = nullptr, *group_idx2 = nullptr;
    float *xyz1 = nullptr, *xyz2 = nullptr, *grouped = nullptr, *act_a = nullptr, *act_b = nullptr,
          *points1 = nullptr, *points2 = nullptr, *pooled3 = nullptr, *hidden = nullptr;
    std::span<float> gemm_scratch;
  };

  // Binds the layers to `weights` (names under `prefix`); the config must be validated.
  PointEncoder(const PointEncoderConfig& config, const PolicyWeights& weights,
               const std::string& prefix = kEncoderPrefix);

  const PointEncoderConfig& config() const { return config_; }
  // Scratch requests (all with lifetime [first_op, last_op]) for one frame, names tagged.
  Plan plan(ArenaPlan& plan, const std::string& tag, int first_op, int last_op) const;
  FrameBuffers bind(const Arena& arena, const Plan& plan) const;

  // field: in_channels × num_points floats, channel-major (rows x, y, z, then features);
  // out: config.feature_dim() floats (out_dim, the pose points' xyz, the part centroids). The field
  // must be finite (the policy checks it).
  void encode(const float* field, const FrameBuffers& b, float* out) const;

  // Multiply-add FLOPs (2 per MAC) of one encode, convs and linears only.
  double flops() const;

 private:
  struct Level {
    std::vector<Layer> mlp;
    int centroids = 0, samples = 0;
  };
  // MLP over P grouped columns starting in b.grouped; returns the buffer holding the output.
  float* run_mlp(const Level& level, std::size_t columns, const FrameBuffers& b) const;

  PointEncoderConfig config_;
  Level levels_[3];
  Layer fc1_, fc2_;
  std::size_t max_grouped_ = 0, max_act_ = 0, gemm_scratch_ = 0;
};

}  // namespace gendp
