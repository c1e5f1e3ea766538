#pragma once
// Training-time augmentation of a whole sample by a random planar rigid motion: one yaw about
// the world z axis and one xy shift, applied alike to every observation frame's field points
// and to every action row's target (position and 6-D rotation). The demonstrations were made
// with fixtures that never move (the twin's mug tree and sharpener), so without it the policy
// can memorise where they are in the world instead of reading them from the field; moved
// together, observation and targets stay consistent (the gripper's points are in the field
// and move with them). Gripper widths, the field's semantic channels and the timing are
// unchanged. Off unless train.augment_shift_m / augment_yaw_deg are set.
#include <cstdint>
#include <span>

#include <torch/torch.h>

namespace gendp::train {

struct PlanarMotion {
  double yaw = 0;         // rad, about the world z axis through the origin
  double dx = 0, dy = 0;  // m, after the turn
};

// From three uniform 32-bit words: yaw uniform in [-max_yaw, max_yaw], dx and dy uniform in
// [-max_shift, max_shift].
PlanarMotion draw_planar_motion(std::span<const std::uint32_t, 3> words, double max_shift_m,
                                double max_yaw_rad);

// fields (..., C, N): channels 0-2 are world xyz; actions (..., 10 * arms): xyz, 6-D rotation
// (two columns of the rotation), gripper per arm, unnormalised. Both float32, changed in
// place (made contiguous first).
void apply_planar_motion(const PlanarMotion& m, torch::Tensor& fields, torch::Tensor& actions,
                         int arms);

}  // namespace gendp::train
