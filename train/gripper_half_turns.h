#pragma once
// Training targets of a symmetric gripper, one representative per grasp. A parallel-jaw
// gripper turned half a turn about its TCP z is the same grasp (core/gripper_symmetry.h), and
// the gripper's points in the field look the same both ways. Demonstrations still record one
// of the two rotations, chosen by whatever the demonstrator had in mind (the Hang Mug oracle:
// the one nearer the wrist's home yaw at both ends of the turn), so the same observation can
// carry either target and the policy learns both (Hang Mug: 30 % of replayed rows came out
// half a turn off). Here each target rotation is replaced by the one of the two whose TCP x
// axis points along a reference axis u: a function of the physical grasp alone. u is the
// principal direction of the training targets' x axes (sign-free), so that as few targets as
// possible sit near the boundary x . u = 0, where the representative jumps; the controller
// tracks the nearer of the two, so a jump inside a chunk moves nothing.
#include <Eigen/Core>
#include <vector>

#include "train/policy_trainer.h"

namespace gendp::train {

// The principal direction of the normalised 6-D rotations' first columns (TCP x axes) over
// every frame and arm of `episodes` (actions (T, 10 * arms)). Zero if there are no frames.
Eigen::Vector3d half_turn_reference_axis(const std::vector<EpisodeTensors>& episodes, int arms);

// Every row of actions (T, 10 * arms) whose TCP x axis has x . u < 0 gets its 6-D rotation
// negated (both columns: the half-turn about z). Returns the number of blocks changed.
std::int64_t canonicalize_half_turns(torch::Tensor& actions, int arms, const Eigen::Vector3d& u);

}  // namespace gendp::train
