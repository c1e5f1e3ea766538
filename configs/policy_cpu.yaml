# A policy small enough to train in about an hour on the 2-core development machine, with
# the paper's structure (PointNet++ SA1/SA2/SA3 + head, 3-level conditional U-Net, FiLM,
# DDPM training with 100 steps) and smaller sizes. Every key is required
# (platform/policy_config_yaml.h).
#
# How the sizes were chosen (libtorch 1.13 CPU, measured 2026-12-13 while the machine ran at
# load average 9-12 from other jobs, so these are pessimistic): one training step =
# encoder over batch x 2 frames + U-Net + backward + AdamW, CPU seconds per step:
#   SA1 256x16, SA2 64x32:  batch 8: 0.44 s  (encoder forward+backward 0.33 s of it)
#   SA1 128x16, SA2 32x16:  batch 8: 0.35 s, batch 32: 1.34 s  -> chosen
#   U-Net [64, 128, 256], k5: forward+backward ~0.035 s per batch of 8 (cheap; kept 3 levels)
# The encoder dominates (its backward through the grouped 1x1 convs), so the centroid counts
# were halved and the U-Net kept. Batch 64 ~ 2.7 CPU-s per step, ~1.4 s wall on 2 threads:
# an hour is ~2600 steps at batch 64 (~165k samples) or ~5000 at batch 32. The runtime step
# for these sizes is far cheaper (see tests/bench/policy_bench.cpp).
policy:
  n_obs_steps: 2
  horizon: 16
  n_action_steps: 8
  arms: 1
  threads: 2
  # Twin state appended to the global condition: none (the published policy), or
  # object_yaw, the object's yaw at reset as (cos, sin): a twin-only diagnostic that deploy
  # refuses (core/policy_config.h).
  privileged: none
  encoder:
    num_points: 1000          # as the paper's pencil task
    in_channels: 4            # xyz + 1 semantic channel
    sa1: {npoint: 128, radius: 0.04, nsample: 16, mlp: [32, 32, 64]}
    sa2: {npoint: 32, radius: 0.08, nsample: 16, mlp: [64, 64, 128]}
    sa3_mlp: [128, 256, 256]
    head_hidden: 256
    out_dim: 128
    ball_query_padding: repeat_first
    # xyz x 20 before the MLPs (deviation from spec §4, which uses metres): in metres the
    # encoder's output hardly varied between scenes and the trained policy ignored them.
    xyz_scale: 20
  unet:
    down_dims: [64, 128, 256]
    kernel_size: 5
    n_groups: 8
    step_embed_dim: 64
    cond_predict_scale: true
  diffusion:
    num_train_timesteps: 100
    clip_sample: true
    sampler: ddim
    num_inference_steps: 16
