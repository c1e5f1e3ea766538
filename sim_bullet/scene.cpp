#include "sim_bullet/scene.h"

#include <btBulletDynamicsCommon.h>

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/init_error.h"

namespace gendp::sim {

struct PhysicsScene::Object {
  std::string name;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btCompoundShape> compound;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> rigid;
  btTransform com_in_object;  // object frame -> COM frame
};

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr btScalar kMargin = btScalar(0.001);
// Object collision group (robot links use 1 << 6).
constexpr int kObjectGroup = 1 << 7;

[[noreturn]] void fail(const std::string& where, const std::string& why) {
  throw InitError("sim::PhysicsScene: " + where + ": " + why);
}

void require_finite(const std::string& where, double v) {
  if (!std::isfinite(v)) fail(where, "must be finite");
}

btTransform to_bt(const BodyPose& p, const std::string& where) {
  double n2 = 0.0;
  for (double v : p.position) require_finite(where + ".position", v);
  for (double v : p.orientation_xyzw) {
    require_finite(where + ".orientation_xyzw", v);
    n2 += v * v;
  }
  if (!(n2 > 0.0)) fail(where + ".orientation_xyzw", "must have a nonzero norm");
  const double inv = 1.0 / std::sqrt(n2);
  const auto& q = p.orientation_xyzw;
  return btTransform(
      btQuaternion(static_cast<btScalar>(q[0] * inv), static_cast<btScalar>(q[1] * inv),
                   static_cast<btScalar>(q[2] * inv), static_cast<btScalar>(q[3] * inv)),
      btVector3(static_cast<btScalar>(p.position[0]), static_cast<btScalar>(p.position[1]),
                static_cast<btScalar>(p.position[2])));
}

BodyPose from_bt(const btTransform& t) {
  BodyPose out;
  const btVector3& p = t.getOrigin();
  const btQuaternion q = t.getRotation();
  out.position = {p.x(), p.y(), p.z()};
  out.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

// Shape and its volume (for the mass split over the pieces).
std::unique_ptr<btCollisionShape> make_shape(const ShapePiece& piece, const std::string& where,
                                             double& volume) {
  auto positive = [&](int i) {
    const double v = piece.size[static_cast<std::size_t>(i)];
    if (!std::isfinite(v) || v <= 0.0) {
      fail(where, "size[" + std::to_string(i) + "] must be finite and > 0");
    }
    return static_cast<btScalar>(v);
  };
  const auto& s = piece.size;
  std::unique_ptr<btCollisionShape> shape;
  switch (piece.kind) {
    case ShapePiece::Kind::kBox:
      shape = std::make_unique<btBoxShape>(btVector3(positive(0), positive(1), positive(2)));
      volume = 8.0 * s[0] * s[1] * s[2];
      shape->setMargin(
          std::min(kMargin, static_cast<btScalar>(0.25 * std::min({s[0], s[1], s[2]}))));
      return shape;
    case ShapePiece::Kind::kSphere:
      shape = std::make_unique<btSphereShape>(positive(0));
      volume = 4.0 / 3.0 * kPi * s[0] * s[0] * s[0];
      return shape;
    case ShapePiece::Kind::kCylinderZ:
      shape = std::make_unique<btCylinderShapeZ>(btVector3(positive(0), positive(0), positive(1)));
      volume = kPi * s[0] * s[0] * 2.0 * s[1];
      shape->setMargin(std::min(kMargin, static_cast<btScalar>(0.25 * std::min(s[0], s[1]))));
      return shape;
    case ShapePiece::Kind::kCapsuleZ:
      shape = std::make_unique<btCapsuleShapeZ>(positive(0), 2 * positive(1));
      volume = kPi * s[0] * s[0] * 2.0 * s[1] + 4.0 / 3.0 * kPi * s[0] * s[0] * s[0];
      return shape;
    case ShapePiece::Kind::kConvexHull: {
      if (piece.points.size() < 4) fail(where, "a convex hull needs at least 4 points");
      auto hull = std::make_unique<btConvexHullShape>();
      btVector3 lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
      for (const auto& p : piece.points) {
        for (double v : p) require_finite(where + ".points", v);
        const btVector3 b(static_cast<btScalar>(p[0]), static_cast<btScalar>(p[1]),
                          static_cast<btScalar>(p[2]));
        hull->addPoint(b, false);
        lo.setMin(b);
        hi.setMax(b);
      }
      hull->recalcLocalAabb();
      hull->setMargin(kMargin);
      const btVector3 ext = hi - lo;
      // Bounding-box volume times 0.5: a rough share for splitting the mass between pieces.
      volume = 0.5 * std::max(1e-12, static_cast<double>(ext.x() * ext.y() * ext.z()));
      return hull;
    }
  }
  fail(where, "unknown piece kind");
}

}  // namespace

PhysicsScene::PhysicsScene(const PhysicsSceneConfig& config) {
  const double hz = config.world.step_hz;
  const double ratio = hz / 50.0;
  if (!std::isfinite(hz) || std::fabs(ratio - std::round(ratio)) > 1e-9) {
    fail("world.step_hz",
         "must be a multiple of 50 (the controller runs at 50 Hz), got " + std::to_string(hz));
  }
  world_ = std::make_unique<World>(config.world);
}

PhysicsScene::~PhysicsScene() {
  if (!world_) return;
  for (auto it = objects_.rbegin(); it != objects_.rend(); ++it) {
    world_->bullet().removeRigidBody((*it)->rigid.get());
  }
}

ObjectId PhysicsScene::add_object(const std::string& name, const RigidSpec& spec,
                                  const BodyPose& pose) {
  const std::string where = "object '" + name + "'";
  for (const auto& o : objects_) {
    if (o->name == name) fail(where, "duplicate object name");
  }
  if (spec.pieces.empty()) fail(where, "has no collision pieces");
  if (!std::isfinite(spec.mass) || spec.mass < 0.0) fail(where + " mass", "must be >= 0");
  for (auto [field, v] : {std::pair<const char*, double>{"friction", spec.friction},
                          {"restitution", spec.restitution},
                          {"rolling_friction", spec.rolling_friction},
                          {"spinning_friction", spec.spinning_friction}}) {
    if (!std::isfinite(v) || v < 0.0) fail(where + " " + field, "must be finite and >= 0");
  }
  auto obj = std::make_unique<Object>();
  obj->name = name;
  auto built = std::make_unique<btCompoundShape>();
  std::vector<double> volumes;
  for (std::size_t i = 0; i < spec.pieces.size(); ++i) {
    const std::string pw = where + " piece " + std::to_string(i);
    double vol = 0.0;
    auto shape = make_shape(spec.pieces[i], pw, vol);
    built->addChildShape(to_bt(spec.pieces[i].local, pw + ".local"), shape.get());
    volumes.push_back(vol);
    obj->shapes.push_back(std::move(shape));
  }
  const btTransform start = to_bt(pose, where + " pose");
  btVector3 inertia(0, 0, 0);
  obj->com_in_object.setIdentity();
  if (spec.mass > 0.0 && spec.centre_of_mass) {
    const auto& c = *spec.centre_of_mass;
    for (double v : c) require_finite(where + " centre_of_mass", v);
    obj->com_in_object.setOrigin(btVector3(static_cast<btScalar>(c[0]), static_cast<btScalar>(c[1]),
                                           static_cast<btScalar>(c[2])));
    obj->compound = std::make_unique<btCompoundShape>();
    for (int ch = 0; ch < built->getNumChildShapes(); ++ch) {
      obj->compound->addChildShape(obj->com_in_object.inverse() * built->getChildTransform(ch),
                                   built->getChildShape(ch));
    }
    obj->compound->calculateLocalInertia(static_cast<btScalar>(spec.mass), inertia);
    for (int k = 0; k < 3; ++k) {
      inertia[k] = std::max(inertia[k], static_cast<btScalar>(spec.min_inertia));
    }
  } else if (spec.mass > 0.0) {
    // Re-centre the compound at its principal axes so that Bullet's body frame is the COM.
    double total = 0.0;
    for (double v : volumes) total += v;
    std::vector<btScalar> masses;
    for (double v : volumes) masses.push_back(static_cast<btScalar>(spec.mass * v / total));
    btTransform principal;
    built->calculatePrincipalAxisTransform(masses.data(), principal, inertia);
    obj->compound = std::make_unique<btCompoundShape>();
    for (int c = 0; c < built->getNumChildShapes(); ++c) {
      obj->compound->addChildShape(principal.inverse() * built->getChildTransform(c),
                                   built->getChildShape(c));
    }
    obj->com_in_object = principal;
    for (int k = 0; k < 3; ++k) {
      inertia[k] = std::max(inertia[k], static_cast<btScalar>(spec.min_inertia));
    }
  } else {
    obj->compound = std::move(built);
  }
  obj->motion = std::make_unique<btDefaultMotionState>(start * obj->com_in_object);
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(spec.mass), obj->motion.get(),
                                                obj->compound.get(), inertia);
  info.m_friction = static_cast<btScalar>(spec.friction);
  info.m_restitution = static_cast<btScalar>(spec.restitution);
  info.m_rollingFriction = static_cast<btScalar>(spec.rolling_friction);
  info.m_spinningFriction = static_cast<btScalar>(spec.spinning_friction);
  obj->rigid = std::make_unique<btRigidBody>(info);
  obj->rigid->setActivationState(DISABLE_DEACTIVATION);  // no sleeping: a grasp must wake it
  world_->bullet().addRigidBody(obj->rigid.get(), kObjectGroup, btBroadphaseProxy::AllFilter);
  objects_.push_back(std::move(obj));
  return static_cast<ObjectId>(objects_.size() - 1);
}

const PhysicsScene::Object& PhysicsScene::object(ObjectId id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= objects_.size()) {
    throw std::out_of_range("sim::PhysicsScene: no object with id " + std::to_string(id));
  }
  return *objects_[static_cast<std::size_t>(id)];
}

ObjectId PhysicsScene::find(const std::string& name) const {
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i]->name == name) return static_cast<ObjectId>(i);
  }
  fail("object '" + name + "'", "no such object in the scene");
}

const std::string& PhysicsScene::name(ObjectId id) const {
  return object(id).name;
}

BodyPose PhysicsScene::pose(ObjectId id) const {
  const Object& o = object(id);
  return from_bt(o.rigid->getCenterOfMassTransform() * o.com_in_object.inverse());
}

std::array<double, 3> PhysicsScene::linear_velocity(ObjectId id) const {
  const btVector3& v = object(id).rigid->getLinearVelocity();
  return {v.x(), v.y(), v.z()};
}

std::array<double, 3> PhysicsScene::angular_velocity(ObjectId id) const {
  const btVector3& v = object(id).rigid->getAngularVelocity();
  return {v.x(), v.y(), v.z()};
}

void PhysicsScene::set_pose(ObjectId id, const BodyPose& pose) {
  (void)object(id);  // range check
  Object& o = *objects_[static_cast<std::size_t>(id)];
  const btTransform t = to_bt(pose, "object '" + o.name + "' pose") * o.com_in_object;
  o.rigid->setCenterOfMassTransform(t);
  o.motion->setWorldTransform(t);
  o.rigid->setLinearVelocity(btVector3(0, 0, 0));
  o.rigid->setAngularVelocity(btVector3(0, 0, 0));
}

btRigidBody* PhysicsScene::rigid_body(ObjectId id) {
  (void)object(id);
  return objects_[static_cast<std::size_t>(id)]->rigid.get();
}

bool PhysicsScene::in_contact(ObjectId a, ObjectId b, double tol) const {
  const btCollisionObject* oa = object(a).rigid.get();
  const btCollisionObject* ob = object(b).rigid.get();
  btDispatcher* d = world_->bullet().getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
    if (!((pm->getBody0() == oa && pm->getBody1() == ob) ||
          (pm->getBody0() == ob && pm->getBody1() == oa))) {
      continue;
    }
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      if (pm->getContactPoint(c).getDistance() <= static_cast<btScalar>(tol)) return true;
    }
  }
  return false;
}

std::vector<btRigidBody*> PhysicsScene::dynamic_bodies() {
  std::vector<btRigidBody*> out;
  for (auto& o : objects_) {
    if (o->rigid->getInvMass() > 0) out.push_back(o->rigid.get());
  }
  return out;
}

}  // namespace gendp::sim
