#include "core/action_decoding.h"

#include <cmath>

#include "core/rotation_repr.h"

namespace gendp {

bool decode_arm_action(std::span<const float> block, ArmAction& out) {
  if (block.size() != kArmActionDim) return false;
  for (float v : block) {
    if (!std::isfinite(v)) return false;
  }
  Rot6d r6;
  for (int i = 0; i < 6; ++i) r6[i] = block[static_cast<std::size_t>(3 + i)];
  const Eigen::Matrix3d r = rot6d_to_matrix(r6);
  for (int i = 0; i < 3; ++i) out.xyz[i] = block[static_cast<std::size_t>(i)];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.rotation[3 * i + j] = static_cast<float>(r(i, j));
  }
  out.gripper = block[9];
  return true;
}

bool decode_actions(std::span<const float> actions, std::size_t arms, std::span<ArmAction> out) {
  if (arms == 0 || actions.size() % (kArmActionDim * arms) != 0) return false;
  const std::size_t blocks = actions.size() / kArmActionDim;
  if (out.size() != blocks) return false;
  for (std::size_t b = 0; b < blocks; ++b) {
    if (!decode_arm_action(actions.subspan(b * kArmActionDim, kArmActionDim), out[b])) {
      return false;
    }
  }
  return true;
}

}  // namespace gendp
