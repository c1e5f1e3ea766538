#pragma once
// A minimal deterministic Bullet world: btMultiBodyDynamicsWorld with a
// btMultiBodyConstraintSolver, a static table box whose top surface is the plane z = 0,
// gravity (0, 0, gravity_z), and fixed stepping.
//
// Stepping: every step is stepSimulation(1 / step_hz, 0): with maxSubSteps = 0 Bullet takes
// exactly one internal step of that size (no accumulator, no interpolation), so the state
// after n steps depends only on the world's contents and n. Two worlds built with the same
// config and the same add_* calls in the same order, stepped the same number of times, give
// bit-identical poses within one build (Bullet here is the Debian single-precision build,
// so btScalar is float; poses are returned widened to double).
//
// Errors (init-time, gendp::InitError, the message names the field):
//   config.step_hz not finite or < 240 (this includes <= 0); config.gravity_z not finite;
//   a table half extent not finite or <= 0; table_friction not finite or < 0;
//   add_box / add_sphere with a half extent / radius or mass not finite or <= 0, or a
//   non-finite pose, or an orientation of norm 0 (the quaternion is normalised).
// pose() / linear_velocity() of an id this world did not return throws std::out_of_range.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btDefaultMotionState;
class btMultiBodyConstraintSolver;
class btMultiBodyDynamicsWorld;
class btRigidBody;

namespace gendp::sim {

struct WorldConfig {
  double step_hz = 240.0;  // fixed internal step rate, >= 240
  double gravity_z = -9.81;
  std::array<double, 3> table_half_extents = {0.6, 0.6, 0.05};  // top face at z = 0
  double table_friction = 0.8;
  int solver_iterations = 50;  // >= 1
};

struct BodyPose {
  std::array<double, 3> position = {0.0, 0.0, 0.0};
  std::array<double, 4> orientation_xyzw = {0.0, 0.0, 0.0, 1.0};
};

using BodyId = std::int32_t;

class World {
 public:
  explicit World(const WorldConfig& config = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  World(World&&) noexcept;
  World& operator=(World&&) = delete;

  // Dynamic bodies (friction 0.8, restitution 0). Returns the body's id.
  BodyId add_box(const std::array<double, 3>& half_extents, double mass, const BodyPose& pose);
  BodyId add_sphere(double radius, double mass, const BodyPose& pose);

  // n fixed steps of 1 / step_hz (n <= 0 does nothing).
  void step(std::int64_t n = 1);
  // round(seconds * step_hz) steps; non-finite or <= 0 seconds does nothing.
  void step_seconds(double seconds);

  BodyPose pose(BodyId id) const;
  std::array<double, 3> linear_velocity(BodyId id) const;

  double dt() const { return 1.0 / config_.step_hz; }
  std::int64_t steps() const { return steps_; }
  double time_s() const { return static_cast<double>(steps_) * dt(); }
  const WorldConfig& config() const { return config_; }
  // Escape hatch for code that adds multibodies (robots) to the same world.
  btMultiBodyDynamicsWorld& bullet() { return *world_; }

 private:
  struct Body;
  BodyId add_body(std::unique_ptr<btCollisionShape> shape, double mass, const BodyPose& pose);
  const Body& body(BodyId id) const;

  WorldConfig config_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::vector<std::unique_ptr<Body>> bodies_;  // [0] is the table
  std::int64_t steps_ = 0;
};

}  // namespace gendp::sim
