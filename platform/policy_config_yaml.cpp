#include "platform/policy_config_yaml.h"

#include "core/init_error.h"
#include "platform/yaml_fields.h"

namespace gendp {
namespace {

template <class T>
void required(const YamlSection& s, const char* key, T& value) {
  if (!s.has(key)) s.fail(key, "missing");
  s.get(key, value);
}

YamlSection required_section(const YamlSection& s, const char* key) {
  if (!s.has(key)) s.fail(key, "missing section");
  if (!s.node()[key].IsMap()) s.fail(key, "expected a section (a map)");
  return s.section(key);
}

void read_sa(const YamlSection& s, SetAbstractionConfig& sa) {
  s.allow_only({"npoint", "radius", "nsample", "mlp"});
  required(s, "npoint", sa.npoint);
  required(s, "radius", sa.radius);
  required(s, "nsample", sa.nsample);
  required(s, "mlp", sa.mlp);
}

}  // namespace

PolicyConfig parse_policy_config(const YAML::Node& node, const std::string& source) {
  if (!node || !node.IsMap()) throw InitError(source + ": policy: expected a section");
  const YamlSection p(node, source, "policy");
  p.allow_only({"n_obs_steps", "horizon", "n_action_steps", "arms", "threads", "encoder", "unet",
                "diffusion", "privileged"});
  PolicyConfig c;
  required(p, "n_obs_steps", c.n_obs_steps);
  required(p, "horizon", c.horizon);
  required(p, "n_action_steps", c.n_action_steps);
  required(p, "arms", c.arms);
  required(p, "threads", c.threads);
  if (p.has("privileged")) {  // optional, default none (core/policy_config.h)
    std::string privileged;
    p.get("privileged", privileged);
    if (!parse_privileged_state(privileged, c.privileged)) {
      p.fail("privileged", "expected none or object_yaw, got '" + privileged + "'");
    }
  }

  const YamlSection e = required_section(p, "encoder");
  e.allow_only({"num_points", "in_channels", "sa1", "sa2", "sa3_mlp", "head_hidden", "out_dim",
                "ball_query_padding", "xyz_scale", "gripper_points", "pose_points",
                "object_centres", "part_centroids", "part_centroid_floor", "part_direction_from",
                "part_direction_to"});
  required(e, "num_points", c.encoder.num_points);
  required(e, "in_channels", c.encoder.in_channels);
  read_sa(required_section(e, "sa1"), c.encoder.sa1);
  read_sa(required_section(e, "sa2"), c.encoder.sa2);
  required(e, "sa3_mlp", c.encoder.sa3_mlp);
  required(e, "head_hidden", c.encoder.head_hidden);
  required(e, "out_dim", c.encoder.out_dim);
  if (e.has("xyz_scale")) e.get("xyz_scale", c.encoder.xyz_scale);  // optional, default 1
  if (e.has("gripper_points")) e.get("gripper_points", c.encoder.gripper_points);  // default 0
  if (e.has("pose_points")) e.get("pose_points", c.encoder.pose_points);           // default 0
  if (e.has("object_centres")) e.get("object_centres", c.encoder.object_centres);  // default false
  if (e.has("part_centroids")) e.get("part_centroids", c.encoder.part_centroids);  // default false
  if (e.has("part_centroid_floor")) e.get("part_centroid_floor", c.encoder.part_centroid_floor);
  if (e.has("part_direction_from")) e.get("part_direction_from", c.encoder.part_direction_from);
  if (e.has("part_direction_to")) e.get("part_direction_to", c.encoder.part_direction_to);
  std::string padding;
  required(e, "ball_query_padding", padding);
  if (padding == "repeat_first") {
    c.encoder.padding = kernels::BallQueryPadding::kRepeatFirst;
  } else if (padding == "minus_one") {
    c.encoder.padding = kernels::BallQueryPadding::kMinusOne;
  } else {
    e.fail("ball_query_padding", "expected repeat_first or minus_one, got '" + padding + "'");
  }

  const YamlSection u = required_section(p, "unet");
  u.allow_only({"down_dims", "kernel_size", "n_groups", "step_embed_dim", "cond_predict_scale"});
  required(u, "down_dims", c.unet.down_dims);
  required(u, "kernel_size", c.unet.kernel_size);
  required(u, "n_groups", c.unet.n_groups);
  required(u, "step_embed_dim", c.unet.step_embed_dim);
  required(u, "cond_predict_scale", c.unet.cond_predict_scale);

  const YamlSection d = required_section(p, "diffusion");
  d.allow_only({"num_train_timesteps", "clip_sample", "sampler", "num_inference_steps"});
  required(d, "num_train_timesteps", c.diffusion.num_train_timesteps);
  required(d, "clip_sample", c.diffusion.clip_sample);
  std::string sampler;
  required(d, "sampler", sampler);
  if (sampler == "ddpm") {
    c.diffusion.sampler = SamplerKind::kDdpm;
  } else if (sampler == "ddim") {
    c.diffusion.sampler = SamplerKind::kDdim;
  } else {
    d.fail("sampler", "expected ddpm or ddim, got '" + sampler + "'");
  }
  required(d, "num_inference_steps", c.diffusion.num_inference_steps);

  try {
    c.validate();
  } catch (const InitError& err) {
    throw InitError(source + ": " + err.what());
  }
  return c;
}

PolicyConfig load_policy_config(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InitError(path + ": cannot read YAML: " + e.what());
  }
  if (!root.IsMap() || !root["policy"]) throw InitError(path + ": policy: missing section");
  return parse_policy_config(root["policy"], path);
}

}  // namespace gendp
