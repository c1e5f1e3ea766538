#pragma once
// Decoding of the policy's action vector: one 10-D block per arm,
//   [x, y, z, r0 .. r5, gripper]   world frame, metres; r = 6-D rotation (spec §5: the first
//   two columns of the rotation matrix), turned into a rotation matrix by Gram-Schmidt
//   (core/rotation_repr.h, which also defines what a degenerate 6-vector becomes: always a
//   rotation, never NaN).
// A block holding a non-finite value does not decode: the functions return false and the
// policy step reports it instead of acting on it.
#include <cstddef>
#include <span>

namespace gendp {

inline constexpr std::size_t kArmActionDim = 10;

struct ArmAction {
  float xyz[3] = {0, 0, 0};
  float rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, columns b1 b2 b3
  float gripper = 0;
};

// One arm block (10 floats) into an ArmAction; false (out untouched) if a value is not finite
// or the block is not 10 floats.
bool decode_arm_action(std::span<const float> block, ArmAction& out);

// `steps` rows of 10·arms values into steps·arms ArmActions (row-major: step, then arm).
// False on a size mismatch or a non-finite block (out may be partly written then).
bool decode_actions(std::span<const float> actions, std::size_t arms, std::span<ArmAction> out);

}  // namespace gendp
