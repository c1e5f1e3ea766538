#pragma once
// Every size of the GenDP policy (spec §4-§5): the PointNet++ observation encoder, the
// conditional 1-D U-Net, the diffusion schedule and the action layout. Plain data with
// validate() (InitError naming the field); presets paper() (the authors' sizes) and cpu()
// (sizes chosen so a full training run fits in about an hour on a 2-core machine; see
// configs/policy_cpu.yaml for the measurement behind them).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "kernels/ball_query.h"

namespace gendp {

struct SetAbstractionConfig {
  int npoint = 512;      // centroids picked by FPS
  float radius = 0.04f;  // ball-query radius, metres
  int nsample = 32;      // neighbours per centroid
  std::vector<int> mlp;  // output channels of each 1×1 conv + ReLU layer
};

struct PointEncoderConfig {
  int num_points = 4000;  // N, points per field frame
  int in_channels = 6;    // C = 3 (xyz) + S semantic channels
  SetAbstractionConfig sa1{512, 0.04f, 32, {64, 64, 128}};
  SetAbstractionConfig sa2{128, 0.08f, 64, {128, 128, 256}};
  std::vector<int> sa3_mlp{256, 512, 1024};  // group-all level
  int head_hidden = 512;                     // fc1 out
  int out_dim = 256;                         // fc2 out: features per frame
  kernels::BallQueryPadding padding = kernels::BallQueryPadding::kRepeatFirst;
  // Multiplies every xyz the MLPs read (SA1/SA2 neighbour-minus-centroid, SA3 absolute); the
  // ball queries still use metres. 1 = the published encoder (spec §4). In metres the
  // relative offsets are <= 4-8 cm, so at PyTorch's default init the features hardly depend
  // on geometry and the max-pooled global feature barely varies with the scene; gendp's
  // trained presets use 20 (SA1 offsets ~ +-0.8), as pointnet2_ops' normalize_xyz does.
  float xyz_scale = 1.0f;
  // Proprioception read off the cloud (a deviation from spec §4; 0 = off, the published
  // encoder). The field appends gripper_points points at fixed places on the gripper links,
  // in a fixed order (core/robot_surface_points.h), as the frame's last points; the encoder
  // appends the xyz (times xyz_scale) of pose_points of them, evenly spread over that block
  // (pose_point_index), to its output. Five or more on the hand fix its pose and the finger
  // points the opening, exactly, where the max-pooled feature only approximates them.
  int gripper_points = 0;
  int pose_points = 0;
  // SA1's centres by FPS over the object points only, the first num_points - gripper_points
  // (a deviation from spec §4; false = the published encoder). Ball queries still search every
  // point. At the home pose FPS puts a third of 128 centres on the gripper block and 1-2 on a
  // mug's handle (scripts/sa1_centres.py); the gripper's pose then comes from pose_points.
  bool object_centres = false;
  // Part centroids (a deviation from spec §4; false = the published encoder). Per semantic
  // channel s, over the object points (the first num_points - gripper_points), with weights
  // w_i = max(channel_s(i) - part_centroid_floor, 0) and W = sum w_i: the weighted mean xyz
  // (times xyz_scale; 0 when W = 0) and W / (W + 1), appended after the pose points. It hands
  // the network where each part is (the handle against the body gives the mug's yaw), which
  // the 128 SA1 centres carry only when one lands on the part (1-2 on a handle,
  // scripts/sa1_centres.py).
  bool part_centroids = false;
  float part_centroid_floor = 0.5f;
  // Part direction (a deviation from spec §4; -1 / -1 = off, the published encoder). With
  // part_centroids, the unit xy vector from channel part_direction_from's centroid to channel
  // part_direction_to's, appended after the part centroids; (0, 0) when either channel is
  // nowhere above the floor or the two centroids coincide in xy. For a mug, body (1) -> handle
  // (0) is its yaw as (cos, sin), the quantity the privileged-yaw diagnostic was handed as
  // twin state (results/experiments/hang_mug_privileged_yaw), here read off the field.
  int part_direction_from = -1;
  int part_direction_to = -1;
  int semantic_channels() const { return in_channels - 3; }
  int part_centroid_dim() const { return part_centroids ? 4 * semantic_channels() : 0; }
  bool part_direction() const { return part_direction_from >= 0 || part_direction_to >= 0; }
  int part_direction_dim() const { return part_direction() ? 2 : 0; }
  // Points SA1's FPS draws its centres from.
  int centre_points() const { return object_centres ? num_points - gripper_points : num_points; }
  // Features per frame: out_dim, then 3 per pose point (x, y, z of point 0 first), then 4 per
  // semantic channel with part_centroids (x, y, z, W / (W + 1) of channel 0 first), then the
  // part direction's x, y.
  int feature_dim() const {
    return out_dim + 3 * pose_points + part_centroid_dim() + part_direction_dim();
  }
  // Index in the frame of pose point j < pose_points: the middle of the j-th of pose_points
  // equal slices of the gripper block.
  int pose_point_index(int j) const {
    return num_points - gripper_points + (2 * j + 1) * gripper_points / (2 * pose_points);
  }
};

struct UnetConfig {
  std::vector<int> down_dims{512, 1024, 2048};
  int kernel_size = 5;
  int n_groups = 8;
  int step_embed_dim = 128;        // diffusion_step_embed_dim
  bool cond_predict_scale = true;  // FiLM scale and bias (false: bias only)
};

enum class SamplerKind : std::uint8_t { kDdpm, kDdim };

// Twin state appended to the global condition (a deviation from spec §5, for diagnostics in
// the twin only: a robot does not know it, so deploy refuses such a policy). kObjectYaw: the
// manipulated object's yaw as reset drew it, (cos, sin), the same for every step of an
// episode. It asks whether a policy told the mug's yaw turns its wrist right from the first
// chunk, i.e. whether the field's encoding of the yaw is what is missing.
enum class PrivilegedState : std::uint8_t { kNone, kObjectYaw };

struct DiffusionConfig {
  int num_train_timesteps = 100;  // squaredcos_cap_v2 betas, epsilon prediction
  bool clip_sample = true;        // to [-1, 1]
  SamplerKind sampler = SamplerKind::kDdpm;
  int num_inference_steps = 100;  // DDPM: fixed_small variance; DDIM: eta = 0
};

struct PolicyConfig {
  PointEncoderConfig encoder;
  UnetConfig unet;
  DiffusionConfig diffusion;
  int n_obs_steps = 2;     // frames conditioning one step
  int horizon = 16;        // predicted actions per chunk
  int n_action_steps = 8;  // executed, starting at n_obs_steps - 1 (Diffusion Policy)
  int arms = 1;            // one 10-D block (xyz, rot6d, gripper) per arm
  int threads = 1;         // runtime worker threads (the caller's Executor must match)
  PrivilegedState privileged = PrivilegedState::kNone;

  int action_dim() const { return 10 * arms; }
  int privileged_dim() const { return privileged == PrivilegedState::kObjectYaw ? 2 : 0; }
  // Encoder features of the n_obs_steps frames (oldest first), then privileged_dim floats.
  int global_cond_dim() const { return n_obs_steps * encoder.feature_dim() + privileged_dim(); }
  int cond_dim() const { return unet.step_embed_dim + global_cond_dim(); }
  int action_start() const { return n_obs_steps - 1; }

  // Throws InitError naming the first bad field, e.g. "policy config: unet.n_groups = 7 does
  // not divide unet.down_dims[0] = 512".
  void validate() const;

  // The architecture as flat key -> value strings (weight-file metadata, "gendp.policy.*").
  // Only what fixes the weights' meaning: runtime choices (sampler, steps, threads) excluded.
  std::map<std::string, std::string> architecture_metadata() const;

  static PolicyConfig paper();
  static PolicyConfig cpu();
};

const char* sampler_name(SamplerKind kind);
const char* padding_name(kernels::BallQueryPadding padding);
// "none" / "object_yaw"; parse_privileged_state returns false for any other text.
const char* privileged_state_name(PrivilegedState state);
bool parse_privileged_state(const std::string& text, PrivilegedState& state);

}  // namespace gendp
