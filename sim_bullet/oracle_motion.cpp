#include "sim_bullet/oracle_motion.h"

#include <algorithm>
#include <cmath>

namespace gendp::sim {

bool MotionGenerator::step_towards(const Eigen::Isometry3d& goal, double speed,
                                   double angular_speed, double dt) {
  const Eigen::Vector3d d = goal.translation() - cmd_.translation();
  const Eigen::Quaterniond q0(cmd_.linear()), q1(goal.linear());
  const double dist = d.norm();
  const double angle = q0.angularDistance(q1);
  double f = 1.0;
  if (dist > 1e-12) f = std::min(f, speed * dt / dist);
  if (angle > 1e-12) f = std::min(f, angular_speed * dt / angle);
  if (f >= 1.0) {
    cmd_ = goal;
    return true;
  }
  cmd_.translation() += f * d;
  cmd_.linear() = q0.slerp(f, q1).toRotationMatrix();
  return false;
}

Eigen::Matrix3d top_down_rotation(const Eigen::Vector3d& closing) {
  Eigen::Vector3d y(closing.x(), closing.y(), 0.0);
  y.normalize();
  const Eigen::Vector3d z(0.0, 0.0, -1.0);
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

double tcp_yaw(const Eigen::Matrix3d& r) {
  return std::atan2(r(1, 0), r(0, 0));
}

double wrap_angle(double a) {
  constexpr double kTwoPi = 6.28318530717958647692;
  a = std::fmod(a + 3.14159265358979323846, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - 3.14159265358979323846;
}

bool above_grasp(const Eigen::Isometry3d& tcp, const Eigen::Isometry3d& grasp) {
  const Eigen::Vector3d d = tcp.translation() - grasp.translation();
  return d.head<2>().norm() <= kDescendRadiusM && d.z() >= -0.002 && d.z() <= kDescendHeightM;
}

bool start_holding_takeover(MotionGenerator& m, const Eigen::Isometry3d& tcp, double lift_m,
                            Eigen::Isometry3d& goal) {
  m.reset(tcp, 0.0);
  if (!(lift_m > 0.0)) return false;
  goal = lifted(tcp, lift_m);
  return true;
}

bool start_grasping_takeover(MotionGenerator& m, const Eigen::Isometry3d& tcp, double width,
                             const Eigen::Isometry3d& grasp, double open_width) {
  m.reset(tcp, width);
  if (!above_grasp(tcp, grasp)) return false;
  m.set_gripper(open_width);
  return true;
}

}  // namespace gendp::sim
