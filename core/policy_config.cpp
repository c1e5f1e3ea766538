#include "core/policy_config.h"

#include <cmath>
#include <cstdio>

#include "core/init_error.h"

namespace gendp {
namespace {

[[noreturn]] void bad(const std::string& what) {
  throw InitError("policy config: " + what);
}

void require_positive(int v, const std::string& field) {
  if (v < 1) bad(field + " = " + std::to_string(v) + " must be >= 1");
}

void require_layers(const std::vector<int>& mlp, const std::string& field) {
  if (mlp.empty()) bad(field + " must list at least one layer");
  for (std::size_t i = 0; i < mlp.size(); ++i) {
    require_positive(mlp[i], field + "[" + std::to_string(i) + "]");
  }
}

void validate_sa(const SetAbstractionConfig& sa, const std::string& name, int available) {
  require_positive(sa.npoint, name + ".npoint");
  if (sa.npoint > available) {
    bad(name + ".npoint = " + std::to_string(sa.npoint) + " exceeds the " +
        std::to_string(available) + " points it samples from");
  }
  if (!(sa.radius > 0.0f) || !std::isfinite(sa.radius)) {
    bad(name + ".radius must be a finite value > 0");
  }
  require_positive(sa.nsample, name + ".nsample");
  require_layers(sa.mlp, name + ".mlp");
}

std::string join(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s.push_back(',');
    s.append(std::to_string(v[i]));
  }
  return s;
}

std::string float_text(float f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  return buf;
}

}  // namespace

const char* sampler_name(SamplerKind kind) {
  return kind == SamplerKind::kDdpm ? "ddpm" : "ddim";
}

const char* privileged_state_name(PrivilegedState state) {
  return state == PrivilegedState::kObjectYaw ? "object_yaw" : "none";
}

bool parse_privileged_state(const std::string& text, PrivilegedState& state) {
  if (text == "none") {
    state = PrivilegedState::kNone;
  } else if (text == "object_yaw") {
    state = PrivilegedState::kObjectYaw;
  } else {
    return false;
  }
  return true;
}

const char* padding_name(kernels::BallQueryPadding padding) {
  return padding == kernels::BallQueryPadding::kRepeatFirst ? "repeat_first" : "minus_one";
}

void PolicyConfig::validate() const {
  const PointEncoderConfig& e = encoder;
  require_positive(e.num_points, "encoder.num_points");
  if (e.in_channels < 3) {
    bad("encoder.in_channels = " + std::to_string(e.in_channels) + " must be >= 3 (xyz first)");
  }
  validate_sa(e.sa1, "encoder.sa1", e.num_points);
  validate_sa(e.sa2, "encoder.sa2", e.sa1.npoint);
  require_layers(e.sa3_mlp, "encoder.sa3_mlp");
  require_positive(e.head_hidden, "encoder.head_hidden");
  require_positive(e.out_dim, "encoder.out_dim");
  if (!(e.xyz_scale > 0) || !std::isfinite(e.xyz_scale)) {
    bad("encoder.xyz_scale = " + float_text(e.xyz_scale) + " must be finite and > 0");
  }
  if (e.gripper_points < 0 || e.gripper_points > e.num_points) {
    bad("encoder.gripper_points = " + std::to_string(e.gripper_points) + " must be in [0, " +
        "encoder.num_points = " + std::to_string(e.num_points) + "]");
  }
  if (e.pose_points < 0 || e.pose_points > e.gripper_points) {
    bad("encoder.pose_points = " + std::to_string(e.pose_points) +
        " must be in [0, encoder.gripper_points = " + std::to_string(e.gripper_points) + "]");
  }
  if (e.object_centres && (e.gripper_points < 1 || e.centre_points() < e.sa1.npoint)) {
    bad("encoder.object_centres needs encoder.gripper_points >= 1 and at least sa1.npoint = " +
        std::to_string(e.sa1.npoint) +
        " object points (num_points - gripper_points = " + std::to_string(e.centre_points()) + ")");
  }
  if (e.part_centroids && e.semantic_channels() < 1) {
    bad("encoder.part_centroids needs semantic channels (encoder.in_channels = " +
        std::to_string(e.in_channels) + ", xyz only)");
  }
  if (e.part_centroids && e.gripper_points >= e.num_points) {
    bad("encoder.part_centroids needs object points (encoder.gripper_points = " +
        std::to_string(e.gripper_points) + " = encoder.num_points)");
  }
  if (e.part_direction()) {
    const int S = e.semantic_channels();
    const std::string which =
        "encoder.part_direction_from = " + std::to_string(e.part_direction_from) +
        ", encoder.part_direction_to = " + std::to_string(e.part_direction_to);
    if (!e.part_centroids) bad(which + " needs encoder.part_centroids: true");
    if (e.part_direction_from < 0 || e.part_direction_from >= S || e.part_direction_to < 0 ||
        e.part_direction_to >= S || e.part_direction_from == e.part_direction_to) {
      bad(which + ": two different semantic channels in [0, " + std::to_string(S) +
          "), or both -1 (off)");
    }
  }
  if (!(e.part_centroid_floor >= 0.0f && e.part_centroid_floor < 1.0f)) {
    bad("encoder.part_centroid_floor = " + float_text(e.part_centroid_floor) +
        " must be in [0, 1) (the channels are clamped cosine similarities)");
  }

  const UnetConfig& u = unet;
  if (u.down_dims.empty()) bad("unet.down_dims must list at least one level");
  require_positive(u.n_groups, "unet.n_groups");
  for (std::size_t i = 0; i < u.down_dims.size(); ++i) {
    const std::string f = "unet.down_dims[" + std::to_string(i) + "]";
    require_positive(u.down_dims[i], f);
    if (u.down_dims[i] % u.n_groups != 0) {
      bad("unet.n_groups = " + std::to_string(u.n_groups) + " does not divide " + f + " = " +
          std::to_string(u.down_dims[i]));
    }
  }
  if (u.kernel_size < 1 || u.kernel_size % 2 == 0) {
    bad("unet.kernel_size = " + std::to_string(u.kernel_size) + " must be odd and >= 1");
  }
  if (u.step_embed_dim < 4 || u.step_embed_dim % 2 != 0) {
    bad("unet.step_embed_dim = " + std::to_string(u.step_embed_dim) + " must be even and >= 4");
  }

  const DiffusionConfig& d = diffusion;
  require_positive(d.num_train_timesteps, "diffusion.num_train_timesteps");
  if (d.num_inference_steps < 1 || d.num_inference_steps > d.num_train_timesteps) {
    bad("diffusion.num_inference_steps = " + std::to_string(d.num_inference_steps) +
        " must be in [1, diffusion.num_train_timesteps = " + std::to_string(d.num_train_timesteps) +
        "]");
  }

  require_positive(n_obs_steps, "n_obs_steps");
  require_positive(horizon, "horizon");
  const int levels = static_cast<int>(u.down_dims.size());
  if (levels > 1 && horizon % (1 << (levels - 1)) != 0) {
    bad("horizon = " + std::to_string(horizon) +
        " must be divisible by 2^(levels - 1) = " + std::to_string(1 << (levels - 1)) +
        " (unet.down_dims has " + std::to_string(levels) + " levels)");
  }
  require_positive(n_action_steps, "n_action_steps");
  if (action_start() + n_action_steps > horizon) {
    bad("n_action_steps = " + std::to_string(n_action_steps) + " from step n_obs_steps - 1 = " +
        std::to_string(action_start()) + " runs past horizon = " + std::to_string(horizon));
  }
  require_positive(arms, "arms");
  require_positive(threads, "threads");
}

std::map<std::string, std::string> PolicyConfig::architecture_metadata() const {
  std::map<std::string, std::string> m;
  const std::string p = "gendp.policy.";
  m[p + "encoder.num_points"] = std::to_string(encoder.num_points);
  m[p + "encoder.in_channels"] = std::to_string(encoder.in_channels);
  const SetAbstractionConfig* sas[2] = {&encoder.sa1, &encoder.sa2};
  for (int i = 0; i < 2; ++i) {
    const std::string s = p + "encoder.sa" + std::to_string(i + 1) + ".";
    m[s + "npoint"] = std::to_string(sas[i]->npoint);
    m[s + "radius"] = float_text(sas[i]->radius);
    m[s + "nsample"] = std::to_string(sas[i]->nsample);
    m[s + "mlp"] = join(sas[i]->mlp);
  }
  m[p + "encoder.sa3_mlp"] = join(encoder.sa3_mlp);
  m[p + "encoder.head_hidden"] = std::to_string(encoder.head_hidden);
  m[p + "encoder.out_dim"] = std::to_string(encoder.out_dim);
  m[p + "encoder.padding"] = padding_name(encoder.padding);
  // Only when not 1, so files written before the option load unchanged.
  if (encoder.xyz_scale != 1.0f) m[p + "encoder.xyz_scale"] = float_text(encoder.xyz_scale);
  if (encoder.pose_points > 0) {  // likewise
    m[p + "encoder.gripper_points"] = std::to_string(encoder.gripper_points);
    m[p + "encoder.pose_points"] = std::to_string(encoder.pose_points);
  }
  if (encoder.object_centres) {  // likewise
    m[p + "encoder.gripper_points"] = std::to_string(encoder.gripper_points);
    m[p + "encoder.object_centres"] = "true";
  }
  if (encoder.part_centroids) {  // likewise
    m[p + "encoder.gripper_points"] = std::to_string(encoder.gripper_points);
    m[p + "encoder.part_centroids"] = "true";
    m[p + "encoder.part_centroid_floor"] = float_text(encoder.part_centroid_floor);
  }
  if (encoder.part_direction()) {  // likewise
    m[p + "encoder.part_direction_from"] = std::to_string(encoder.part_direction_from);
    m[p + "encoder.part_direction_to"] = std::to_string(encoder.part_direction_to);
  }
  m[p + "unet.down_dims"] = join(unet.down_dims);
  m[p + "unet.kernel_size"] = std::to_string(unet.kernel_size);
  m[p + "unet.n_groups"] = std::to_string(unet.n_groups);
  m[p + "unet.step_embed_dim"] = std::to_string(unet.step_embed_dim);
  m[p + "unet.cond_predict_scale"] = unet.cond_predict_scale ? "true" : "false";
  m[p + "diffusion.num_train_timesteps"] = std::to_string(diffusion.num_train_timesteps);
  m[p + "diffusion.beta_schedule"] = "squaredcos_cap_v2";
  m[p + "diffusion.prediction_type"] = "epsilon";
  m[p + "diffusion.clip_sample"] = diffusion.clip_sample ? "true" : "false";
  m[p + "n_obs_steps"] = std::to_string(n_obs_steps);
  m[p + "horizon"] = std::to_string(horizon);
  m[p + "arms"] = std::to_string(arms);
  // Only when set, so files written before the option load unchanged.
  if (privileged != PrivilegedState::kNone) m[p + "privileged"] = privileged_state_name(privileged);
  return m;
}

PolicyConfig PolicyConfig::paper() {
  return PolicyConfig{};  // the defaults are the authors' hang-mug sizes
}

PolicyConfig PolicyConfig::cpu() {
  // Sizes chosen by measuring libtorch training steps on the 2-core development machine
  // (configs/policy_cpu.yaml records the numbers).
  PolicyConfig c;
  c.encoder.num_points = 1000;
  c.encoder.in_channels = 4;
  c.encoder.sa1 = {128, 0.04f, 16, {32, 32, 64}};
  c.encoder.sa2 = {32, 0.08f, 16, {64, 64, 128}};
  c.encoder.sa3_mlp = {128, 256, 256};
  c.encoder.head_hidden = 256;
  c.encoder.out_dim = 128;
  c.encoder.xyz_scale = 20;  // see PointEncoderConfig::xyz_scale
  c.unet.down_dims = {64, 128, 256};
  c.unet.kernel_size = 5;
  c.unet.n_groups = 8;
  c.unet.step_embed_dim = 64;
  c.diffusion.sampler = SamplerKind::kDdim;
  c.diffusion.num_inference_steps = 16;
  return c;
}

}  // namespace gendp
