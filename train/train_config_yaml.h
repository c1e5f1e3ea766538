#pragma once
// The `train:` section of a task config into TrainConfig (train/policy_trainer.h):
//
//   train:
//     steps: 3000             # optimiser steps
//     batch_size: 64
//     lr: 1.0e-4              # AdamW (spec §5)
//     betas: [0.95, 0.999]
//     weight_decay: 1.0e-6
//     warmup_steps: 500       # cosine schedule with linear warm-up
//     ema_power: 0.75         # EMA decay warm-up power
//     ema_max_decay: 0.9999
//     grad_clip_norm: 0       # 0 = off
//     seed: 0
//     checkpoint_every: 500
//     val_every: 200
//     val_batches: 4
//     val_ratio: 0.1          # held-out episodes for validation
//     log_every: 10
//     threads: 2              # libtorch intra-op threads
//
// Unknown keys / wrong types -> InitError naming the file and key; then validate().
#include <string>

#include "platform/yaml_fields.h"
#include "train/policy_trainer.h"

namespace gendp::train {

TrainConfig parse_train_config(const YAML::Node& root, const std::string& source);

}  // namespace gendp::train
