#pragma once
// A URDF robot built as a Bullet btMultiBody in a sim::World.
//
// The URDF is parsed with urdfdom. Every URDF link becomes a multibody link (the root link is
// the fixed base, placed at config.base_pose); revolute / continuous / prismatic / fixed
// joints map to Bullet's joint types. Link frames in Bullet are the links' centres of mass
// with principal inertia axes (a non-diagonal URDF inertia tensor is diagonalised), so every
// pose this class returns is converted back to the URDF link frame. Collision shapes come
// from the URDF's <collision> primitives (box, cylinder, sphere); mesh collisions are
// replaced by a convex hull of the mesh's vertices when a mesh loader is given (see
// RobotBodyConfig::mesh_hull_points). Links of one robot never collide with each other.
//
// Control: every actuated joint has an implicit PD motor (btMultiBodyJointMotor: the solver
// drives the joint velocity towards v_target + kp (q_target - q) / dt, with the impulse
// bounded by the joint's URDF effort limit times dt), and every joint with limits has a
// btMultiBodyJointLimitConstraint. Prismatic joints are the gripper fingers: they share one
// opening target and their force is bounded by config.finger_force_limit_n (the Panda's
// continuous grasp force is about 70 N).
//
// Grasp assist (optional, off by default): when enabled and the gripper is commanded to close
// (at least kCloseCommandM narrower than its widest command since the last grasp), a fixed
// constraint between the hand link and a dynamic rigid body is created only once *both*
// finger pads squeeze that body (fingers_squeeze: a fingertip resting on an object's top is no
// grasp, a real gripper could not lift it so); it is removed as soon as the commanded opening
// grows again.
// With `align_elongated` (enable_grasp_assist; the twin's tasks turn it on from twin revision 3,
// TaskConfig::grasp_assist_aligns), a long object (its collision box at least kElongatedRatio times
// longer than wide, e.g. a pencil) is held as a squeeze between flat parallel pads leaves it: its
// long axis turned into the pads' plane (square to the closing axis) about the point of the axis
// nearest the fingers, and that axis centred between the fingers; the body is moved there when the
// assist engages (a real squeeze does it within a few hundredths of a second), unless it would not
// fit between the fingers as they stand or would sink kAlignPenetrationM deeper into another body
// (then it is held as it lies, as without the rule). Without it the fixed constraint freezes a
// pencil squeezed at an angle as it lies, where real pads turn it flat, and Bullet's fingers alone
// mostly lose it (results/experiments/insert_pencil_wide_open/).
// update_grasp() must be called once per physics step to apply this rule.
//
// Errors (gendp::InitError naming the file / link / joint): unreadable or malformed URDF,
// no actuated joint, an unsupported joint type (floating, planar), an unknown link name.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim_bullet/world.h"

class btMultiBody;
class btMultiBodyJointMotor;
class btMultiBodyJointLimitConstraint;
class btMultiBodyFixedConstraint;
class btCollisionObject;
class btRigidBody;
class btTransform;

namespace gendp::sim {

struct RobotBodyConfig {
  std::string urdf_path;
  BodyPose base_pose;  // world pose of the URDF root link
  // Motor gains in Bullet's normalised form: kp is the fraction of the position error removed
  // per step, kd the weight of the velocity error.
  double arm_position_gain = 0.3;
  double arm_velocity_gain = 1.0;
  double finger_position_gain = 0.3;
  double finger_force_limit_n = 70.0;
  double default_effort_limit = 100.0;  // used where the URDF gives effort 0
  double finger_friction = 2.0;
  double link_friction = 0.8;
  // Returns the vertices of a URDF mesh file (already scaled) for a convex-hull collision; when
  // empty, a <collision><mesh> element is an InitError.
  std::function<std::vector<std::array<double, 3>>(const std::string& filename,
                                                   const std::array<double, 3>& scale)>
      mesh_hull_points;
};

class RobotBody {
 public:
  RobotBody(World& world, const RobotBodyConfig& config);
  ~RobotBody();
  RobotBody(const RobotBody&) = delete;
  RobotBody& operator=(const RobotBody&) = delete;

  // Actuated non-prismatic joints (the arm), in URDF tree (depth-first) order.
  int num_arm_joints() const { return static_cast<int>(arm_joints_.size()); }
  const std::vector<std::string>& arm_joint_names() const { return arm_joint_names_; }
  const std::vector<double>& arm_lower_limits() const { return arm_lower_; }
  const std::vector<double>& arm_upper_limits() const { return arm_upper_; }
  int num_finger_joints() const { return static_cast<int>(finger_joints_.size()); }
  // Sum of the finger joint limits' upper ends (full opening, m).
  double max_gripper_width() const { return max_width_; }

  // Teleport the joints (zero velocity) and hold them there.
  void reset_arm(const std::vector<double>& q);
  void reset_gripper(double width);

  // PD targets (arm: size num_arm_joints; an empty velocity means zero).
  void set_arm_targets(const std::vector<double>& q, const std::vector<double>& qd = {});
  void set_gripper_target(double width);
  double gripper_target() const { return gripper_target_; }

  std::vector<double> arm_positions() const;
  std::vector<double> arm_velocities() const;
  double gripper_width() const;  // sum of the finger joint positions
  std::vector<double> finger_positions() const;
  std::vector<double> finger_velocities() const;

  // World pose of a URDF link frame (forward kinematics of the current state).
  BodyPose link_pose(const std::string& link) const;
  int link_index(const std::string& link) const;  // -1 = base; InitError if unknown
  BodyPose link_pose(int index) const;

  // True when the link's collider has a contact point with `object` at distance <= tol.
  bool link_touches(int index, const btCollisionObject* object, double tol = 1e-3) const;
  bool fingers_touch(const btCollisionObject* object, double tol = 1e-3) const;
  // True when each finger touches `object` with its pad, the face towards the other finger:
  // a contact at distance <= tol on the finger's inner half whose normal pushes across the
  // finger (robot_body.cpp gives the angles). Fingertips pressed onto an object's top, or the
  // outside of a finger against it, touch but do not squeeze it.
  bool fingers_squeeze(const btCollisionObject* object, double tol = 1e-3) const;

  // Grasp assist (see the header comment).
  void enable_grasp_assist(const std::string& hand_link, std::vector<btRigidBody*> candidates,
                           bool align_elongated = false);
  static constexpr double kElongatedRatio = 3.0;
  // The squared pose may not sink deeper than this into another body than the body already is.
  static constexpr double kAlignPenetrationM = 0.004;
  void update_grasp();
  bool grasp_engaged() const { return grasp_ != nullptr; }
  const btRigidBody* grasped_body() const { return grasped_; }

  btMultiBody& multibody() { return *mb_; }
  const btMultiBody& multibody() const { return *mb_; }

 private:
  struct Link;
  void release_grasp();
  const Link& finger_link(int f) const;  // f = 0, 1 (finger_joints_ must hold two)
  // The deepest overlap (m, >= 0) of `body` with any collision object but the two fingers.
  double penetration_other_than_fingers(btCollisionObject& body) const;
  btTransform com_transform(int index) const;  // Bullet COM frame of a link (-1 = base)

  World& world_;
  RobotBodyConfig config_;
  std::unique_ptr<btMultiBody> mb_;
  std::vector<std::unique_ptr<Link>> links_;  // [0] = base, [i + 1] = multibody link i
  std::vector<std::string> link_names_;
  std::vector<int> arm_joints_;     // multibody link indices
  std::vector<int> finger_joints_;  // multibody link indices
  std::vector<std::string> arm_joint_names_;
  std::vector<double> arm_lower_, arm_upper_, finger_upper_;
  double max_width_ = 0.0;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors_;  // arm then fingers
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits_;
  double gripper_target_ = 0.0;

  int hand_link_ = -2;
  bool align_elongated_ = false;
  std::vector<btRigidBody*> grasp_candidates_;
  std::unique_ptr<btMultiBodyFixedConstraint> grasp_;
  const btRigidBody* grasped_ = nullptr;
  double grasp_width_at_close_ = 0.0;
  double held_width_ = 0.0;
  // Widest commanded opening since the last grasp engaged (see the header comment).
  static constexpr double kCloseCommandM = 5e-3;
  double open_peak_ = 0.0;
};

}  // namespace gendp::sim
