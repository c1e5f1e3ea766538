# Hang Mug in the twin: Ours (xyz + 3 mug-part channels).
# gendp train --config configs/hang_mug.yaml --data data/hang_mug_around_demos --out runs/hang_mug
# (demonstrations from gendp collect --camera-rig around: scripts/reproduce.sh)
# Backbone: the SIMULATED twin-parts stand-in for DINOv2 (part labels rendered by the twin);
# for real cameras set backbone.kind: dinov2 and make refs with gendp refs from-file.
task: hang_mug
field:
  preset: hang_mug          # spec §1: N 4000, gripper points, S 3, workspace box
  feature_dim: 384
robot:
  urdf: assets/robots/panda/panda.urdf
  gripper_links: {panda_leftfinger: 0.2, panda_rightfinger: 0.2, panda_hand: 0.4, panda_link6: 0.2}
backbone:
  kind: twin-parts
  threads: 1
refs: configs/refs/hang_mug_twin_parts.npy
train:
  steps: 3000
  batch_size: 64
  # Deviation from spec §5 (1e-4): at the few thousand steps a 2-core machine affords, 1e-3
  # learned the observation 3x faster (Insert Pencil, 3000 steps: open-loop chunk error
  # 31 mm vs 93 mm with 1e-4, `gendp replay`).
  lr: 1.0e-3
  betas: [0.95, 0.999]
  weight_decay: 1.0e-6
  warmup_steps: 500
  ema_power: 0.75
  ema_max_decay: 0.9999
  grad_clip_norm: 0
  seed: 0
  checkpoint_every: 500
  val_every: 250
  val_batches: 4
  val_ratio: 0.05
  log_every: 10
  threads: 2
  # true gives each grasp one target rotation of the two the symmetric gripper allows
  # (train/gripper_half_turns.h). Off: the bundled policies were trained without it, and the
  # one experiment with it did not help (results/experiments/hang_mug_symmetric_gripper_6000);
  # the twin's controller tracks the nearer of a target and its half-turn either way.
  symmetric_gripper: false
  # Random planar motion per training sample (train/scene_augmentation.h): xy shift up to
  # augment_shift_m, yaw up to augment_yaw_deg, field and targets together. 0 = off (as the
  # bundled policies were trained).
  augment_shift_m: 0
  augment_yaw_deg: 0
  # Dropout before the encoder's last Linear, training only (spec §4: 0.4; the bundled
  # policies were trained with it).
  encoder_dropout: 0.4
  # Windows whose last observed frame is before start_frames drawn start_weight times as often
  # (train/sequence_sampler.h): where the policy must read the scene to choose its first
  # motion. 0 / 1 = uniform draws (as the bundled policies were trained).
  start_frames: 0
  start_weight: 1
# The policy: the cpu preset's sizes (configs/policy_cpu.yaml says how they were chosen),
# encoder sized for this task's field.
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
    num_points: 4000
    in_channels: 6
    sa1: {npoint: 128, radius: 0.04, nsample: 16, mlp: [32, 32, 64]}
    sa2: {npoint: 32, radius: 0.08, nsample: 16, mlp: [64, 64, 128]}
    sa3_mlp: [128, 256, 256]
    head_hidden: 256
    out_dim: 128
    ball_query_padding: repeat_first
    # xyz x 20 before the MLPs (deviation from spec §4, which uses metres): in metres the
    # encoder's output hardly varied between scenes and the trained policy ignored them.
    xyz_scale: 20
    # The bundled Hang Mug recipe adds four options to the published encoder (policy_config.h;
    # results/experiments/hang_mug_part_centroids: with the first three, on the around rig,
    # 36 % seen / 36 % unseen against 14 % / 10 % for the published encoder, paired p = 7e-5;
    # the part direction then 68 % / 58 %).
    # Proprioception from the cloud: the xyz of pose_points of the field's gripper_points
    # gripper points join the feature (0 / 0 = off, the published encoder).
    gripper_points: 400
    pose_points: 8
    # SA1's centres from the object points only, not the gripper block (false = the published
    # encoder; true needs gripper_points, and pose_points for the gripper's pose).
    object_centres: true
    # Per semantic channel, the mean xyz of the object points weighted by how far the channel
    # rises above part_centroid_floor, and that weight's share W / (W + 1): how the encoder
    # reads the mug's yaw (false = the published encoder; needs semantic channels). Floor 0.4,
    # not 0.5: unseen mugs' handles light the handle channel only to 0.45-0.62.
    part_centroids: true
    part_centroid_floor: 0.4
    # The unit xy vector from one channel's centroid to another's (channels 0 handle, 1 body,
    # 2 rim): body -> handle, the mug's yaw as (cos, sin), read off the field (-1 / -1 = off;
    # results/experiments/hang_mug_part_direction: 68 % / 58 % against 36 % / 36 % without).
    part_direction_from: 1
    part_direction_to: 0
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
