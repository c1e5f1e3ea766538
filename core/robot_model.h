#pragma once
// Kinematic robot model from a URDF (parsed with urdfdom), and forward kinematics.
//
// Pinocchio-style split: RobotModel is immutable after construction (links in a topological
// order, joint origins, axes, limits, visual geometry); RobotData is the per-call workspace
// (one world pose per link) sized at init. forward_kinematics and frame_jacobian only read the
// model, write the data, and allocate nothing.
//
// Positions q: one entry per independent moving joint (revolute, continuous, prismatic; a
// joint with <mimic> is NOT a position — it follows q[target] * multiplier + offset), in the
// depth-first order of the URDF tree (urdfdom lists children by joint name). For the Panda:
// panda_joint1..7, then panda_finger_joint1 (panda_finger_joint2 mimics it): 8 positions.
//
// Frames: a link's frame is its URDF joint frame (urdf: child link frame = joint frame);
// link pose = parent pose * joint origin * joint motion (rotation about / translation along
// the unit axis). World = base pose * root link frame.
//
// Errors at init (InitError naming the file): unreadable or malformed URDF (urdfdom also
// prints its reason via console_bridge), floating or planar joints, a zero joint axis, a
// mimic whose target is missing or not a position, a package:// mesh URI.
// First, before Eigen: silences GCC 12's false AVX-512 warnings (see kernels/simd.h).
#include "kernels/simd.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh_file.h"
#include "core/step_status.h"

namespace gendp {

enum class JointType { kFixed, kRevolute, kPrismatic };

struct JointLimits {
  double lower = 0, upper = 0;  // rad or m; +-infinity for continuous joints
  double velocity = 0, effort = 0;
};

// One <visual> geometry of a link, in the link frame.
struct LinkVisual {
  enum class Kind { kMesh, kBox, kCylinder, kSphere };
  Kind kind = Kind::kMesh;
  std::string mesh_path;                    // kMesh: resolved path (relative to the URDF's folder)
  std::array<double, 3> scale = {1, 1, 1};  // kMesh
  std::array<double, 3> size = {0, 0, 0};   // kBox: x y z; kCylinder: radius, length; kSphere: r
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

// How a non-root link moves relative to its parent.
struct LinkJoint {
  std::string name;  // URDF joint name
  JointType type = JointType::kFixed;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // parent link -> joint frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the joint frame
  int position = -1;        // index into q that drives it; -1 for fixed
  double multiplier = 1.0;  // joint value = multiplier * q[position] + offset (mimic)
  double offset = 0.0;
  bool mimic = false;
};

class RobotModel {
 public:
  // Parses a URDF file; mesh paths resolve against its folder.
  static RobotModel from_urdf_file(const std::string& path);
  // Parses URDF text; `source_name` is used in errors, `mesh_dir` resolves relative meshes.
  static RobotModel from_urdf_string(const std::string& xml, const std::string& source_name,
                                     const std::string& mesh_dir);

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }

  int num_links() const { return static_cast<int>(link_names_.size()); }
  const std::string& link_name(int link) const { return link_names_[link]; }
  int link_parent(int link) const { return link_parent_[link]; }  // -1 for the root (link 0)
  const LinkJoint& link_joint(int link) const { return link_joint_[link]; }  // link > 0
  std::span<const LinkVisual> link_visuals(int link) const { return link_visuals_[link]; }
  // -1 when absent.
  int find_link(std::string_view name) const;
  // Throws InitError "robot '<file>': no link named '<name>' (<what>)".
  int require_link(std::string_view name, std::string_view what) const;

  int num_positions() const { return static_cast<int>(position_names_.size()); }
  const std::string& position_name(int i) const { return position_names_[i]; }
  int position_link(int i) const { return position_link_[i]; }  // the link the joint moves
  const JointLimits& limits(int i) const { return limits_[i]; }
  // -1 when `joint` is not a position (absent, fixed or mimic).
  int find_position(std::string_view joint) const;

  // Positions on the path root -> link, root first (mimic joints contribute to the
  // position they follow; each position listed once). Init-time helper (allocates).
  std::vector<int> chain_positions(int link) const;
  // Links on the path root -> link (both included), root first. Init-time helper.
  std::vector<int> chain_links(int link) const;

 private:
  RobotModel() = default;

  std::string name_, source_;
  std::vector<std::string> link_names_;
  std::vector<int> link_parent_;
  std::vector<LinkJoint> link_joint_;  // [0] unused (root)
  std::vector<std::vector<LinkVisual>> link_visuals_;
  std::vector<std::string> position_names_;
  std::vector<int> position_link_;
  std::vector<JointLimits> limits_;
};

// All visual geometry of `link` as one triangle mesh in the link frame: mesh files loaded
// (core/mesh_file.h, URDF scale applied) and primitives tessellated (box: 12 triangles;
// cylinder: kPrimitiveSegments sides; sphere: kPrimitiveSegments x kPrimitiveSegments / 2
// UV cells), each moved by its visual origin. Empty for a link without visuals. Init-time
// (reads files, allocates); InitError names the mesh file and the link.
inline constexpr int kPrimitiveSegments = 32;
TriangleMesh load_link_mesh(const RobotModel& model, int link);

// Per-call workspace of one arm: world pose of every link.
struct RobotData {
  explicit RobotData(const RobotModel& model) : link_world(model.num_links()) {}
  std::vector<Eigen::Isometry3d> link_world;
};

// Fills data.link_world for positions q (size num_positions()). kBadInput if q or data have the
// wrong size, kNonFiniteInput if q or the base pose has a NaN/inf (data then unchanged).
// Limits are not enforced (q is what the robot measured). No allocation.
StepStatus forward_kinematics(const RobotModel& model, const Eigen::Isometry3d& base,
                              std::span<const double> q, RobotData& data);

// Geometric Jacobian (world frame) of the point `point_world` rigidly attached to `link`,
// after forward_kinematics: rows 0-2 linear velocity, rows 3-5 angular velocity, one column
// per position (zero for positions not on the chain). jac must be 6 x num_positions().
StepStatus frame_jacobian(const RobotModel& model, const RobotData& data, int link,
                          const Eigen::Vector3d& point_world,
                          Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jac);

// Column of the Jacobian contributed by the joint that moves `joint_link` (unit joint rate,
// multiplier included) at `point_world`; zero for a fixed joint.
Eigen::Matrix<double, 6, 1> joint_motion_column(const RobotModel& model, const RobotData& data,
                                                int joint_link, const Eigen::Vector3d& point_world);

// Several arms (the same or different models), each with a world base pose; the set's
// position vector is the arms' q one after another (arm a at position_offset(a)).
struct ArmPlacement {
  std::string name;
  std::shared_ptr<const RobotModel> model;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
};

class RobotSet {
 public:
  explicit RobotSet(std::vector<ArmPlacement> arms);  // InitError: empty, null model, dup name

  int num_arms() const { return static_cast<int>(arms_.size()); }
  const ArmPlacement& arm(int a) const { return arms_[a]; }
  const RobotModel& model(int a) const { return *arms_[a].model; }
  const Eigen::Isometry3d& base(int a) const { return arms_[a].base; }
  int position_offset(int a) const { return offsets_[a]; }
  int num_positions() const { return offsets_.back(); }
  std::span<const double> arm_positions(std::span<const double> q, int a) const {
    return q.subspan(offsets_[a], offsets_[a + 1] - offsets_[a]);
  }

 private:
  std::vector<ArmPlacement> arms_;
  std::vector<int> offsets_;  // num_arms + 1
};

struct RobotSetData {
  explicit RobotSetData(const RobotSet& set);
  std::vector<RobotData> arms;
};

// Forward kinematics of every arm; q has set.num_positions() entries. No allocation.
StepStatus forward_kinematics(const RobotSet& set, std::span<const double> q, RobotSetData& data);

}  // namespace gendp
