#include "train/train_config_yaml.h"

namespace gendp::train {

TrainConfig parse_train_config(const YAML::Node& root, const std::string& source) {
  TrainConfig c;
  const YamlSection s(root["train"], source, "train");
  // Bin-packed by hand: clang-format puts a 20-key list one key per line.
  // clang-format off
  s.allow_only({"steps", "batch_size", "lr", "betas", "weight_decay", "warmup_steps", "ema_power",
                "ema_max_decay", "grad_clip_norm", "seed", "checkpoint_every", "val_every",
                "val_batches", "val_ratio", "log_every", "threads", "symmetric_gripper",
                "augment_shift_m", "augment_yaw_deg", "encoder_dropout", "start_frames",
                "start_weight"});
  // clang-format on
  s.get("steps", c.steps);
  s.get("batch_size", c.batch_size);
  s.get("lr", c.lr);
  std::array<double, 2> betas{c.beta1, c.beta2};
  if (s.has("betas")) {
    s.get("betas", betas);
    c.beta1 = betas[0];
    c.beta2 = betas[1];
  }
  s.get("weight_decay", c.weight_decay);
  s.get("warmup_steps", c.warmup_steps);
  s.get("ema_power", c.ema.power);
  s.get("ema_max_decay", c.ema.max_decay);
  s.get("grad_clip_norm", c.grad_clip_norm);
  s.get("seed", c.seed);
  s.get("checkpoint_every", c.checkpoint_every);
  s.get("val_every", c.val_every);
  s.get("val_batches", c.val_batches);
  s.get("val_ratio", c.val_ratio);
  s.get("log_every", c.log_every);
  s.get("threads", c.threads);
  s.get("symmetric_gripper", c.symmetric_gripper);
  s.get("augment_shift_m", c.augment_shift_m);
  s.get("augment_yaw_deg", c.augment_yaw_deg);
  s.get("encoder_dropout", c.encoder_dropout);
  s.get("start_frames", c.start_frames);
  s.get("start_weight", c.start_weight);
  try {
    c.validate();
  } catch (const InitError& e) {
    throw InitError(source + ": " + e.what());
  }
  return c;
}

}  // namespace gendp::train
