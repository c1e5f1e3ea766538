#pragma once
// The common interface of the twin's tasks (Hang Mug, Insert Pencil).
//
// A Task owns one episode's physics: reset(seed, instance) rebuilds the scene from scratch
// (fresh World, robot, objects), so an episode depends only on (task config, seed, instance)
// and is bit-identical between runs. step(action) applies one 10 Hz policy action
// (10-D: xyz, 6-D rotation = first two columns of R, gripper opening width in m; world frame,
// target of the robot's TCP) through the ArmController (10 Hz -> 50 Hz interpolation, IK,
// PD at the physics rate) and advances 0.1 s of physics.
//
// Per-seed randomisation (documented ranges, see TaskRandomization): object position over
// the task's area (>= 20 x 20 cm), yaw uniform over the task's yaw range (Task::yaw_range:
// Hang Mug a 90-degree window as in the authors' simulation, Insert Pencil [-pi, pi); with
// TaskConfig::object_yaw "full" every task draws from [-pi, pi)), the instance when the caller
// passes an empty instance id (uniform over the split), and lighting / colour jitter for the
// renderer. All draws come from one std::mt19937_64 seeded with the seed, in a fixed order.
//
// Errors (gendp::InitError): an unknown task name (make_task lists the known ones), an unknown
// instance id (the message lists the split's ids), a bad config field.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim_bullet/arm_controller.h"
#include "sim_bullet/object_instance.h"
#include "sim_bullet/robot_body.h"
#include "sim_bullet/scene.h"

namespace gendp::sim {

constexpr int kPolicyHz = 10;
constexpr int kMaxPolicySteps = 400;

struct TaskConfig {
  std::string robot_urdf;       // empty: the repository's assets/robots/panda/panda.urdf
  std::string split = "train";  // instance split: "train" or "test"
  // Which fixture (mug tree, sharpener) the scene uses, whatever the instance split: "train"
  // is the paper's protocol (seed Table 1: unseen = unseen mugs / pencils; "a fixed mug
  // tree", one sharpener), "test" the held-out fixture, a harder protocol than the paper's.
  std::string fixture = "train";
  // Multiple of 50, >= 240. 500 from twin revision 5 (250 before): a 4.5 mm branch and a 6 mm
  // handle overlap by a few mm per step at 250 Hz when the mug moves at 0.5 m/s.
  double physics_hz = 500.0;
  int max_steps = kMaxPolicySteps;
  bool grasp_assist = true;  // see RobotBody: on a close command, once both fingers touch
  // The assist holds a long object as the pads' squeeze turns it (RobotBody): on from twin
  // revision 3; off only to show what it fixes (tests).
  bool grasp_assist_aligns = true;
  // The object's yaw at reset: "default" draws from the task's range (Task::yaw_range), "full"
  // from [-pi, pi) for every task (Hang Mug's only range before 2026-12-24; a harder protocol
  // than the authors'). Same seed, same draws either way: only the yaw's range differs.
  std::string object_yaw = "default";
  void validate() const;  // InitError naming the field
};

// Renderer-side jitter drawn per seed (the physics does not depend on it).
struct RenderJitter {
  std::array<double, 3> light_direction = {0.0, 0.0, -1.0};  // unit, world frame
  double light_intensity = 1.0;                              // in [0.8, 1.2]
  double ambient = 0.3;                                      // in [0.2, 0.4]
  std::array<double, 3> colour_scale = {1.0, 1.0, 1.0};      // per channel in [0.9, 1.1]
};

// What reset drew (for tests and episode metadata).
struct TaskRandomization {
  std::uint64_t seed = 0;
  std::string instance;
  std::array<double, 2> object_xy = {0.0, 0.0};
  double object_yaw = 0.0;
  RenderJitter render;
};

// Spawn area of the manipulated object, world frame (m).
struct SpawnArea {
  double x_min, x_max, y_min, y_max;
};

// Range of the manipulated object's yaw at reset, rad: uniform over [min, max), then wrapped
// into [-pi, pi) (TaskRandomization::object_yaw).
struct YawRange {
  double min, max;
  bool full_circle() const;  // max - min covers 2 pi
  std::string text() const;  // "[135, 225) deg"
};

class Task {
 public:
  virtual ~Task();
  virtual const char* name() const = 0;
  virtual SpawnArea spawn_area() const = 0;
  // The task's own yaw range (TaskConfig::object_yaw "default"); [-pi, pi) unless a task says.
  virtual YawRange default_yaw_range() const;
  // The range reset draws from under config().object_yaw.
  YawRange yaw_range() const;
  virtual std::vector<std::string> instances(const std::string& split) const = 0;

  // Rebuilds the episode. An empty instance id draws one from config().split.
  void reset(std::uint64_t seed, const std::string& instance = "");
  // One policy step (0.1 s). Returns false (and does nothing) once max_steps were taken.
  bool step(const Action10& action);
  virtual bool success() const = 0;
  // The task's objects with their scene ids (for rendering).
  virtual std::vector<std::pair<const ObjectInstance*, ObjectId>> objects() const = 0;

  int steps_taken() const { return steps_; }
  bool done() const { return steps_ >= config_.max_steps; }
  const TaskConfig& config() const { return config_; }
  const TaskRandomization& randomization() const { return rand_; }

  PhysicsScene& scene() { return *scene_; }
  const PhysicsScene& scene() const { return *scene_; }
  RobotBody& robot() { return *robot_; }
  const RobotBody& robot() const { return *robot_; }
  ArmController& controller() { return *controller_; }
  const ArmController& controller() const { return *controller_; }
  // Pose of the robot's base link in the world.
  const BodyPose& robot_base() const { return base_; }

 protected:
  explicit Task(const TaskConfig& config);
  // Adds the task's objects to scene() at the drawn pose; called by reset after the robot.
  virtual void build_objects(const TaskRandomization& r) = 0;
  // Robot base pose and the joint configuration it starts in.
  virtual BodyPose base_pose() const;
  virtual std::vector<double> home_configuration() const;

 private:
  TaskConfig config_;
  TaskRandomization rand_;
  BodyPose base_;
  int steps_ = 0;
  std::unique_ptr<PhysicsScene> scene_;
  std::unique_ptr<RobotBody> robot_;
  std::unique_ptr<ArmController> controller_;
};

// "hang_mug" or "insert_pencil"; anything else is an InitError listing the known names.
std::unique_ptr<Task> make_task(const std::string& name, const TaskConfig& config = {});
std::vector<std::string> task_names();

// The repository's Panda URDF (found from this source file's location at build time).
std::string default_robot_urdf();

// Success criteria of spec §7, on plain numbers (also used by the tasks).
// Hang Mug: mug height in (0.1, 0.3) m and xy distance mug - holder < 0.1 m.
bool hang_mug_success(const Eigen::Vector3d& mug_position, const Eigen::Vector3d& holder_position);
// Insert Pencil: pencil height > 0.05 m and |cos| of the xy-plane angle between the pencil axis
// and the hole axis > 0.8 (axes in the world frame; either may point either way). An axis
// whose xy projection is shorter than 1e-9 gives false.
bool insert_pencil_success(const Eigen::Vector3d& pencil_position,
                           const Eigen::Vector3d& pencil_axis, const Eigen::Vector3d& hole_axis);

}  // namespace gendp::sim
