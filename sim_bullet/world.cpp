#include "sim_bullet/world.h"

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/init_error.h"

namespace gendp::sim {

struct World::Body {
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> rigid;
};

namespace {

constexpr double kMinStepHz = 240.0;
constexpr double kFriction = 0.8;
// Bullet's default margin (0.04) is meant for metre-sized objects; for table-top objects a
// few centimetres across it would round their corners. btBoxShape keeps its outer half
// extents when the margin changes.
constexpr btScalar kMargin = btScalar(0.002);

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw InitError("sim::World: " + field + " " + why);
}

void require_positive(const std::string& field, double v) {
  if (!std::isfinite(v) || v <= 0.0)
    fail(field, "must be finite and > 0, got " + std::to_string(v));
}

const WorldConfig& validated(const WorldConfig& c) {
  if (!std::isfinite(c.step_hz) || c.step_hz < kMinStepHz) {
    fail("step_hz", "must be finite and >= 240, got " + std::to_string(c.step_hz));
  }
  if (!std::isfinite(c.gravity_z)) fail("gravity_z", "must be finite");
  for (int i = 0; i < 3; ++i) {
    require_positive("table_half_extents[" + std::to_string(i) + "]", c.table_half_extents[i]);
  }
  if (!std::isfinite(c.table_friction) || c.table_friction < 0.0) {
    fail("table_friction", "must be finite and >= 0, got " + std::to_string(c.table_friction));
  }
  if (c.solver_iterations < 1) {
    fail("solver_iterations", "must be >= 1, got " + std::to_string(c.solver_iterations));
  }
  return c;
}

btTransform to_transform(const BodyPose& p) {
  for (double v : p.position) {
    if (!std::isfinite(v)) fail("pose.position", "must be finite");
  }
  double norm2 = 0.0;
  for (double v : p.orientation_xyzw) {
    if (!std::isfinite(v)) fail("pose.orientation_xyzw", "must be finite");
    norm2 += v * v;
  }
  if (!(norm2 > 0.0)) fail("pose.orientation_xyzw", "must have a nonzero norm");
  const double inv = 1.0 / std::sqrt(norm2);
  const auto& q = p.orientation_xyzw;
  btQuaternion rot(btScalar(q[0] * inv), btScalar(q[1] * inv), btScalar(q[2] * inv),
                   btScalar(q[3] * inv));
  return btTransform(
      rot, btVector3(btScalar(p.position[0]), btScalar(p.position[1]), btScalar(p.position[2])));
}

}  // namespace

World::World(const WorldConfig& config)
    : config_(validated(config)),
      collision_config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(collision_config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btMultiBodyConstraintSolver>()),
      world_(std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                        solver_.get(), collision_config_.get())) {
  world_->setGravity(btVector3(0, 0, btScalar(config_.gravity_z)));
  world_->getSolverInfo().m_numIterations = config_.solver_iterations;
  // Split impulse for every penetration (Bullet splits only those deeper than 4 cm): a rigid
  // body's overlap is corrected in position, not by a contact velocity. With the velocity
  // correction a box started 1 cm inside the table left it at 0.5 m/s (250 Hz; 1 m/s at 500 Hz,
  // World.OverlapIsPushedOutWithoutAKick), and a mug released onto the branch, or hanging on
  // it, was thrown off the tree (twin revision 5). Contacts with the robot (a btMultiBody) are
  // unchanged: Bullet's multibody solver does not split.
  world_->getSolverInfo().m_splitImpulse = 1;
  world_->getSolverInfo().m_splitImpulsePenetrationThreshold = 0;

  // The table: a static box whose top face is z = 0.
  const auto& h = config_.table_half_extents;
  auto shape =
      std::make_unique<btBoxShape>(btVector3(btScalar(h[0]), btScalar(h[1]), btScalar(h[2])));
  shape->setMargin(kMargin);
  auto body = std::make_unique<Body>();
  body->motion = std::make_unique<btDefaultMotionState>(
      btTransform(btQuaternion::getIdentity(), btVector3(0, 0, btScalar(-h[2]))));
  btRigidBody::btRigidBodyConstructionInfo info(0, body->motion.get(), shape.get());
  info.m_friction = btScalar(config_.table_friction);
  info.m_restitution = 0;
  body->rigid = std::make_unique<btRigidBody>(info);
  body->shape = std::move(shape);
  world_->addRigidBody(body->rigid.get());
  bodies_.push_back(std::move(body));
}

World::~World() {
  if (!world_) return;  // moved from
  for (auto it = bodies_.rbegin(); it != bodies_.rend(); ++it) {
    world_->removeRigidBody((*it)->rigid.get());
  }
}

World::World(World&&) noexcept = default;

BodyId World::add_body(std::unique_ptr<btCollisionShape> shape, double mass, const BodyPose& pose) {
  require_positive("mass", mass);
  const btTransform start = to_transform(pose);
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(btScalar(mass), inertia);
  auto body = std::make_unique<Body>();
  body->motion = std::make_unique<btDefaultMotionState>(start);
  btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass), body->motion.get(), shape.get(),
                                                inertia);
  info.m_friction = btScalar(kFriction);
  info.m_restitution = 0;
  body->rigid = std::make_unique<btRigidBody>(info);
  body->shape = std::move(shape);
  world_->addRigidBody(body->rigid.get());
  bodies_.push_back(std::move(body));
  return static_cast<BodyId>(bodies_.size() - 1);
}

BodyId World::add_box(const std::array<double, 3>& half_extents, double mass,
                      const BodyPose& pose) {
  for (int i = 0; i < 3; ++i)
    require_positive("half_extents[" + std::to_string(i) + "]", half_extents[i]);
  auto shape = std::make_unique<btBoxShape>(
      btVector3(btScalar(half_extents[0]), btScalar(half_extents[1]), btScalar(half_extents[2])));
  const double min_half = std::min({half_extents[0], half_extents[1], half_extents[2]});
  shape->setMargin(std::min(kMargin, btScalar(0.25 * min_half)));
  return add_body(std::move(shape), mass, pose);
}

BodyId World::add_sphere(double radius, double mass, const BodyPose& pose) {
  require_positive("radius", radius);
  return add_body(std::make_unique<btSphereShape>(btScalar(radius)), mass, pose);
}

void World::step(std::int64_t n) {
  const btScalar h = btScalar(dt());
  for (std::int64_t i = 0; i < n; ++i) {
    world_->stepSimulation(h, 0);
    ++steps_;
  }
}

void World::step_seconds(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return;
  step(std::llround(seconds * config_.step_hz));
}

const World::Body& World::body(BodyId id) const {
  if (id < 1 || static_cast<std::size_t>(id) >= bodies_.size()) {
    throw std::out_of_range("sim::World: no body with id " + std::to_string(id));
  }
  return *bodies_[static_cast<std::size_t>(id)];
}

BodyPose World::pose(BodyId id) const {
  const btTransform& t = body(id).rigid->getCenterOfMassTransform();
  const btVector3& p = t.getOrigin();
  const btQuaternion q = t.getRotation();
  BodyPose out;
  out.position = {p.x(), p.y(), p.z()};
  out.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

std::array<double, 3> World::linear_velocity(BodyId id) const {
  const btVector3& v = body(id).rigid->getLinearVelocity();
  return {v.x(), v.y(), v.z()};
}

}  // namespace gendp::sim
