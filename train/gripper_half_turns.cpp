#include "train/gripper_half_turns.h"

#include <Eigen/Eigenvalues>

namespace gendp::train {

Eigen::Vector3d half_turn_reference_axis(const std::vector<EpisodeTensors>& episodes, int arms) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  std::int64_t n = 0;
  for (const auto& e : episodes) {
    const auto a = e.actions.contiguous();
    const float* p = a.data_ptr<float>();
    for (std::int64_t t = 0; t < a.size(0); ++t) {
      for (int arm = 0; arm < arms; ++arm) {
        const float* r = p + t * a.size(1) + arm * 10 + 3;
        Eigen::Vector3d x(r[0], r[1], r[2]);
        if (!(x.norm() > 1e-9)) continue;
        x.normalize();
        scatter += x * x.transpose();
        ++n;
      }
    }
  }
  if (n == 0) return Eigen::Vector3d::Zero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  return eig.eigenvectors().col(2);  // eigenvalues ascending: the largest is last
}

std::int64_t canonicalize_half_turns(torch::Tensor& actions, int arms, const Eigen::Vector3d& u) {
  actions = actions.contiguous();
  float* p = actions.data_ptr<float>();
  std::int64_t changed = 0;
  for (std::int64_t t = 0; t < actions.size(0); ++t) {
    for (int arm = 0; arm < arms; ++arm) {
      float* r = p + t * actions.size(1) + arm * 10 + 3;
      if (u.x() * r[0] + u.y() * r[1] + u.z() * r[2] >= 0) continue;
      for (int k = 0; k < 6; ++k) r[k] = -r[k];
      ++changed;
    }
  }
  return changed;
}

}  // namespace gendp::train
