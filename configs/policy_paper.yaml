# The GenDP authors' policy sizes (hang mug, simulation; shared/spec/gendp-reference.md §4-§5).
# Every key is required: platform/policy_config_yaml.h.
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
    num_points: 4000          # N_total
    in_channels: 6            # xyz + 3 mug-part channels
    sa1: {npoint: 512, radius: 0.04, nsample: 32, mlp: [64, 64, 128]}
    sa2: {npoint: 128, radius: 0.08, nsample: 64, mlp: [128, 128, 256]}
    sa3_mlp: [256, 512, 1024]
    head_hidden: 512
    out_dim: 256
    ball_query_padding: repeat_first   # minus_one reproduces PyTorch3D-trained checkpoints
  unet:
    down_dims: [512, 1024, 2048]
    kernel_size: 5
    n_groups: 8
    step_embed_dim: 128
    cond_predict_scale: true
  diffusion:
    num_train_timesteps: 100
    clip_sample: true
    sampler: ddpm
    num_inference_steps: 100
