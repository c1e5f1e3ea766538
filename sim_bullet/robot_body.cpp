#include "sim_bullet/robot_body.h"

#include <btBulletDynamicsCommon.h>

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "core/init_error.h"

namespace gendp::sim {

struct RobotBody::Link {
  std::string name;
  btTransform inertial;  // URDF link frame -> Bullet COM frame
  std::unique_ptr<btCompoundShape> compound;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btMultiBodyLinkCollider> collider;
};

namespace {

// Collision groups: robot links collide with everything but other robot links.
constexpr int kRobotGroup = 1 << 6;
constexpr btScalar kMargin = btScalar(0.001);

[[noreturn]] void fail(const std::string& where, const std::string& why) {
  throw InitError("sim::RobotBody: " + where + ": " + why);
}

btTransform to_bt(const urdf::Pose& p) {
  return btTransform(
      btQuaternion(btScalar(p.rotation.x), btScalar(p.rotation.y), btScalar(p.rotation.z),
                   btScalar(p.rotation.w)),
      btVector3(btScalar(p.position.x), btScalar(p.position.y), btScalar(p.position.z)));
}

btTransform to_bt(const BodyPose& p) {
  const auto& q = p.orientation_xyzw;
  btQuaternion r(static_cast<btScalar>(q[0]), static_cast<btScalar>(q[1]),
                 static_cast<btScalar>(q[2]), static_cast<btScalar>(q[3]));
  r.normalize();
  return btTransform(
      r, btVector3(btScalar(p.position[0]), btScalar(p.position[1]), btScalar(p.position[2])));
}

BodyPose from_bt(const btTransform& t) {
  BodyPose out;
  const btVector3& p = t.getOrigin();
  const btQuaternion q = t.getRotation();
  out.position = {p.x(), p.y(), p.z()};
  out.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

// Inertial frame (URDF link -> principal-axes COM frame) and diagonal inertia.
void principal_inertia(const urdf::Inertial* in, btTransform& frame, btVector3& diag,
                       double& mass) {
  frame.setIdentity();
  diag = btVector3(btScalar(1e-4), btScalar(1e-4), btScalar(1e-4));
  mass = 0.01;  // massless links (e.g. a TCP frame) still need a mass in Featherstone
  if (!in || !(in->mass > 0.0)) return;
  mass = in->mass;
  Eigen::Matrix3d I;
  I << in->ixx, in->ixy, in->ixz, in->ixy, in->iyy, in->iyz, in->ixz, in->iyz, in->izz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  Eigen::Vector3d ev = es.eigenvalues().cwiseMax(1e-7);
  const btTransform origin = to_bt(in->origin);
  btMatrix3x3 Rb(btScalar(R(0, 0)), btScalar(R(0, 1)), btScalar(R(0, 2)), btScalar(R(1, 0)),
                 btScalar(R(1, 1)), btScalar(R(1, 2)), btScalar(R(2, 0)), btScalar(R(2, 1)),
                 btScalar(R(2, 2)));
  frame = origin * btTransform(Rb, btVector3(0, 0, 0));
  diag = btVector3(btScalar(ev[0]), btScalar(ev[1]), btScalar(ev[2]));
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open the URDF file");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

RobotBody::RobotBody(World& world, const RobotBodyConfig& config) : world_(world), config_(config) {
  const std::string& path = config_.urdf_path;
  const std::string xml = read_file(path);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    fail(path, std::string("malformed URDF: ") + e.what());
  }
  if (!model || !model->getRoot()) fail(path, "malformed URDF (urdfdom could not parse it)");
  if (!(config_.finger_force_limit_n > 0.0) || !std::isfinite(config_.finger_force_limit_n)) {
    fail("finger_force_limit_n", "must be finite and > 0");
  }

  // Depth-first order of the tree below the root; children in urdfdom's order.
  std::vector<urdf::LinkConstSharedPtr> order;
  std::vector<int> parent;  // index into order, -1 for the root
  {
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack = {{model->getRoot(), -1}};
    while (!stack.empty()) {
      auto [link, par] = stack.back();
      stack.pop_back();
      const int me = static_cast<int>(order.size());
      order.push_back(link);
      parent.push_back(par);
      for (auto it = link->child_links.rbegin(); it != link->child_links.rend(); ++it) {
        stack.push_back({*it, me});
      }
    }
  }
  const int n_links = static_cast<int>(order.size()) - 1;
  if (n_links < 1) fail(path, "the URDF has no joints");

  std::vector<btTransform> inertial(order.size());
  std::vector<btVector3> diag(order.size());
  std::vector<double> mass(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    principal_inertia(order[i]->inertial.get(), inertial[i], diag[i], mass[i]);
  }

  mb_ = std::make_unique<btMultiBody>(n_links, btScalar(mass[0]), diag[0], /*fixedBase=*/true,
                                      /*canSleep=*/false);
  mb_->setBaseWorldTransform(to_bt(config_.base_pose) * inertial[0]);
  mb_->setHasSelfCollision(false);
  mb_->setLinearDamping(0.0);
  mb_->setAngularDamping(0.0);

  std::map<std::string, int> mimic_of;  // joint name -> its multibody link (for fingers)
  std::vector<double> effort(order.size(), config_.default_effort_limit);
  std::vector<bool> actuated(order.size(), false);
  std::vector<bool> prismatic(order.size(), false);
  std::vector<std::pair<double, double>> limit(order.size(), {0.0, 0.0});
  std::vector<bool> has_limit(order.size(), false);

  for (int k = 1; k <= n_links; ++k) {
    const auto& link = order[k];
    const urdf::JointConstSharedPtr joint = link->parent_joint;
    if (!joint) fail(path, "link '" + link->name + "' has no parent joint");
    const int mb_index = k - 1;
    const int mb_parent = parent[k] - 1;  // -1 = base
    const btTransform parent2joint = to_bt(joint->parent_to_joint_origin_transform);
    const btTransform offset_a = inertial[parent[k]].inverse() * parent2joint;
    const btTransform offset_b = inertial[k].inverse();
    const btQuaternion parent_rot_to_this =
        offset_b.getRotation() * offset_a.inverse().getRotation();
    btVector3 axis(btScalar(joint->axis.x), btScalar(joint->axis.y), btScalar(joint->axis.z));
    if (axis.length2() > 0) axis.normalize();
    const btVector3 axis_in_com = quatRotate(offset_b.getRotation(), axis);
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        mb_->setupRevolute(mb_index, btScalar(mass[k]), diag[k], mb_parent, parent_rot_to_this,
                           axis_in_com, offset_a.getOrigin(), -offset_b.getOrigin(), true);
        actuated[k] = true;
        break;
      case urdf::Joint::PRISMATIC:
        mb_->setupPrismatic(mb_index, btScalar(mass[k]), diag[k], mb_parent, parent_rot_to_this,
                            axis_in_com, offset_a.getOrigin(), -offset_b.getOrigin(), true);
        actuated[k] = true;
        prismatic[k] = true;
        break;
      case urdf::Joint::FIXED:
        mb_->setupFixed(mb_index, btScalar(mass[k]), diag[k], mb_parent, parent_rot_to_this,
                        offset_a.getOrigin(), -offset_b.getOrigin());
        break;
      default:
        fail(path, "joint '" + joint->name + "' has an unsupported type (floating/planar)");
    }
    if (actuated[k] && joint->limits) {
      if (joint->limits->effort > 0.0) effort[k] = joint->limits->effort;
      if (joint->type != urdf::Joint::CONTINUOUS) {
        if (!(joint->limits->upper >= joint->limits->lower)) {
          fail(path, "joint '" + joint->name + "' has upper < lower limit");
        }
        has_limit[k] = true;
        limit[k] = {joint->limits->lower, joint->limits->upper};
      }
    }
    mb_->getLink(mb_index).m_jointName = nullptr;
    mb_->getLink(mb_index).m_linkName = nullptr;
  }
  mb_->finalizeMultiDof();

  // Colliders.
  links_.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    auto L = std::make_unique<Link>();
    L->name = order[i]->name;
    L->inertial = inertial[i];
    link_names_.push_back(L->name);
    const bool finger = prismatic[i];
    for (const auto& col : order[i]->collision_array) {
      if (!col || !col->geometry) continue;
      std::unique_ptr<btCollisionShape> shape;
      const std::string where = path + " link '" + L->name + "' collision";
      switch (col->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto* b = static_cast<const urdf::Box*>(col->geometry.get());
          shape = std::make_unique<btBoxShape>(
              btVector3(btScalar(b->dim.x / 2), btScalar(b->dim.y / 2), btScalar(b->dim.z / 2)));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto* c = static_cast<const urdf::Cylinder*>(col->geometry.get());
          shape = std::make_unique<btCylinderShapeZ>(
              btVector3(btScalar(c->radius), btScalar(c->radius), btScalar(c->length / 2)));
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto* s = static_cast<const urdf::Sphere*>(col->geometry.get());
          shape = std::make_unique<btSphereShape>(btScalar(s->radius));
          break;
        }
        case urdf::Geometry::MESH: {
          const auto* m = static_cast<const urdf::Mesh*>(col->geometry.get());
          if (!config_.mesh_hull_points) {
            fail(where, "mesh '" + m->filename + "' needs RobotBodyConfig::mesh_hull_points");
          }
          const auto pts =
              config_.mesh_hull_points(m->filename, {m->scale.x, m->scale.y, m->scale.z});
          if (pts.size() < 4) fail(where, "mesh '" + m->filename + "' has < 4 vertices");
          auto hull = std::make_unique<btConvexHullShape>();
          for (const auto& p : pts) {
            hull->addPoint(btVector3(btScalar(p[0]), btScalar(p[1]), btScalar(p[2])), false);
          }
          hull->recalcLocalAabb();
          hull->optimizeConvexHull();
          shape = std::move(hull);
          break;
        }
        default:
          fail(where, "unsupported geometry");
      }
      shape->setMargin(kMargin);
      if (!L->compound) L->compound = std::make_unique<btCompoundShape>();
      L->compound->addChildShape(inertial[i].inverse() * to_bt(col->origin), shape.get());
      L->shapes.push_back(std::move(shape));
    }
    if (L->compound) {
      const int mb_index = static_cast<int>(i) - 1;
      L->collider = std::make_unique<btMultiBodyLinkCollider>(mb_.get(), mb_index);
      L->collider->setCollisionShape(L->compound.get());
      L->collider->setFriction(btScalar(finger ? config_.finger_friction : config_.link_friction));
      L->collider->setRestitution(0);
      // The base stands on the table: it collides with nothing (it cannot move anyway).
      const int mask = mb_index < 0 ? 0 : (btBroadphaseProxy::AllFilter & ~kRobotGroup);
      if (mb_index < 0) {
        mb_->setBaseCollider(L->collider.get());
      } else {
        mb_->getLink(mb_index).m_collider = L->collider.get();
      }
      world_.bullet().addCollisionObject(L->collider.get(), kRobotGroup, mask);
    }
    links_[i] = std::move(L);
  }
  world_.bullet().addMultiBody(mb_.get(), kRobotGroup, btBroadphaseProxy::AllFilter & ~kRobotGroup);

  // Motors and limits.
  const btScalar dt = btScalar(world_.dt());
  for (int pass = 0; pass < 2; ++pass) {  // arm joints first, then the fingers
    for (int k = 1; k <= n_links; ++k) {
      if (!actuated[k] || prismatic[k] != (pass == 1)) continue;
      const int mb_index = k - 1;
      const double force = pass == 1 ? config_.finger_force_limit_n : effort[k];
      auto motor = std::make_unique<btMultiBodyJointMotor>(mb_.get(), mb_index, btScalar(0),
                                                           btScalar(force) * dt);
      motor->setPositionTarget(
          0, btScalar(pass == 1 ? config_.finger_position_gain : config_.arm_position_gain));
      motor->setVelocityTarget(0, btScalar(config_.arm_velocity_gain));
      world_.bullet().addMultiBodyConstraint(motor.get());
      motors_.push_back(std::move(motor));
      if (has_limit[k]) {
        auto lim = std::make_unique<btMultiBodyJointLimitConstraint>(
            mb_.get(), mb_index, btScalar(limit[k].first), btScalar(limit[k].second));
        world_.bullet().addMultiBodyConstraint(lim.get());
        limits_.push_back(std::move(lim));
      }
      const std::string& jname = order[k]->parent_joint->name;
      if (pass == 0) {
        arm_joints_.push_back(mb_index);
        arm_joint_names_.push_back(jname);
        arm_lower_.push_back(has_limit[k] ? limit[k].first : -1e9);
        arm_upper_.push_back(has_limit[k] ? limit[k].second : 1e9);
      } else {
        finger_joints_.push_back(mb_index);
        finger_upper_.push_back(has_limit[k] ? limit[k].second : 0.04);
        max_width_ += finger_upper_.back();
      }
    }
  }
  if (arm_joints_.empty()) fail(path, "the URDF has no actuated revolute joint");
  reset_arm(std::vector<double>(arm_joints_.size(), 0.0));
  reset_gripper(max_width_);
}

RobotBody::~RobotBody() {
  release_grasp();
  auto& w = world_.bullet();
  for (auto& l : limits_) w.removeMultiBodyConstraint(l.get());
  for (auto& m : motors_) w.removeMultiBodyConstraint(m.get());
  for (auto& L : links_) {
    if (L && L->collider) w.removeCollisionObject(L->collider.get());
  }
  w.removeMultiBody(mb_.get());
}

void RobotBody::reset_arm(const std::vector<double>& q) {
  if (q.size() != arm_joints_.size()) {
    throw std::invalid_argument("RobotBody::reset_arm: expected " +
                                std::to_string(arm_joints_.size()) + " joint values");
  }
  for (std::size_t j = 0; j < q.size(); ++j) {
    mb_->setJointPos(arm_joints_[j], btScalar(q[j]));
    mb_->setJointVel(arm_joints_[j], 0);
  }
  set_arm_targets(q);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  mb_->forwardKinematics(scratch_q, scratch_m);
  mb_->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void RobotBody::reset_gripper(double width) {
  const double w = std::clamp(width, 0.0, max_width_);
  for (std::size_t f = 0; f < finger_joints_.size(); ++f) {
    mb_->setJointPos(finger_joints_[f], btScalar(w * finger_upper_[f] / max_width_));
    mb_->setJointVel(finger_joints_[f], 0);
  }
  open_peak_ = w;  // a teleported hand has no command history
  set_gripper_target(w);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  mb_->forwardKinematics(scratch_q, scratch_m);
  mb_->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void RobotBody::set_arm_targets(const std::vector<double>& q, const std::vector<double>& qd) {
  for (std::size_t j = 0; j < arm_joints_.size() && j < q.size(); ++j) {
    const double target = std::clamp(q[j], arm_lower_[j], arm_upper_[j]);
    motors_[j]->setPositionTarget(btScalar(target), btScalar(config_.arm_position_gain));
    motors_[j]->setVelocityTarget(btScalar(j < qd.size() ? qd[j] : 0.0),
                                  btScalar(config_.arm_velocity_gain));
  }
}

void RobotBody::set_gripper_target(double width) {
  gripper_target_ = std::clamp(width, 0.0, max_width_);
  open_peak_ = std::max(open_peak_, gripper_target_);
  // While a grasp is engaged the fingers hold (1 mm inside) the width they touched at instead
  // of squeezing on through the object against the grasp constraint.
  const double w = grasp_ ? std::max(gripper_target_, held_width_ - 1e-3) : gripper_target_;
  for (std::size_t f = 0; f < finger_joints_.size(); ++f) {
    auto& m = motors_[arm_joints_.size() + f];
    m->setPositionTarget(btScalar(w * finger_upper_[f] / max_width_),
                         btScalar(config_.finger_position_gain));
    m->setVelocityTarget(0, btScalar(config_.arm_velocity_gain));
  }
}

std::vector<double> RobotBody::arm_positions() const {
  std::vector<double> q(arm_joints_.size());
  for (std::size_t j = 0; j < q.size(); ++j) q[j] = mb_->getJointPos(arm_joints_[j]);
  return q;
}

std::vector<double> RobotBody::arm_velocities() const {
  std::vector<double> v(arm_joints_.size());
  for (std::size_t j = 0; j < v.size(); ++j) v[j] = mb_->getJointVel(arm_joints_[j]);
  return v;
}

std::vector<double> RobotBody::finger_positions() const {
  std::vector<double> q(finger_joints_.size());
  for (std::size_t j = 0; j < q.size(); ++j) q[j] = mb_->getJointPos(finger_joints_[j]);
  return q;
}

std::vector<double> RobotBody::finger_velocities() const {
  std::vector<double> v(finger_joints_.size());
  for (std::size_t j = 0; j < v.size(); ++j) v[j] = mb_->getJointVel(finger_joints_[j]);
  return v;
}

double RobotBody::gripper_width() const {
  double w = 0.0;
  for (int f : finger_joints_) w += mb_->getJointPos(f);
  return w;
}

int RobotBody::link_index(const std::string& link) const {
  for (std::size_t i = 0; i < link_names_.size(); ++i) {
    if (link_names_[i] == link) return static_cast<int>(i) - 1;
  }
  throw InitError("sim::RobotBody: " + config_.urdf_path + ": no link named '" + link + "'");
}

BodyPose RobotBody::link_pose(const std::string& link) const {
  return link_pose(link_index(link));
}

btTransform RobotBody::com_transform(int index) const {
  if (index < 0) return mb_->getBaseWorldTransform();
  // localPosToWorld / localFrameToWorld walk the chain with the current joint positions.
  return btTransform(mb_->localFrameToWorld(index, btMatrix3x3::getIdentity()),
                     mb_->localPosToWorld(index, btVector3(0, 0, 0)));
}

BodyPose RobotBody::link_pose(int index) const {
  return from_bt(com_transform(index) *
                 links_[static_cast<std::size_t>(index + 1)]->inertial.inverse());
}

namespace {
// True when fn(point, its position on `collider`) holds for a contact of `collider` with
// `object` at distance <= tol (Bullet's manifolds list the pair in either order).
template <typename Fn>
bool any_contact(btDispatcher* d, const btCollisionObject* collider,
                 const btCollisionObject* object, double tol, Fn&& fn) {
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
    const bool collider_is_a = pm->getBody0() == collider && pm->getBody1() == object;
    const bool collider_is_b = pm->getBody1() == collider && pm->getBody0() == object;
    if (!collider_is_a && !collider_is_b) continue;
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      const btManifoldPoint& pt = pm->getContactPoint(c);
      if (pt.getDistance() > btScalar(tol)) continue;
      if (fn(pt, collider_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB())) return true;
    }
  }
  return false;
}

// A squeeze pushes across the finger: the contact normal within 20 deg of perpendicular to the
// finger's length (a pad on a pencil's vertex, on a rim's outside or, with a pad edge, on its
// curved inside: the oracles' grasps measured within about 5 deg), and within 60 deg of the
// closing axis (not the finger's side faces). Fingertips resting on an object's top push along
// the finger (the normal along it, or 30 deg off perpendicular for a fingertip's edge on the
// slope of a hexagonal pencil's top).
constexpr double kAlongFingerSinMax = 0.342;  // sin 20 deg
constexpr double kClosingAxisCosMin = 0.5;    // cos 60 deg
}  // namespace

bool RobotBody::link_touches(int index, const btCollisionObject* object, double tol) const {
  const Link& L = *links_[static_cast<std::size_t>(index + 1)];
  if (!L.collider || !object) return false;
  return any_contact(world_.bullet().getDispatcher(), L.collider.get(), object, tol,
                     [](const btManifoldPoint&, const btVector3&) { return true; });
}

bool RobotBody::fingers_touch(const btCollisionObject* object, double tol) const {
  if (finger_joints_.empty()) return false;
  for (int f : finger_joints_) {
    if (!link_touches(f, object, tol)) return false;
  }
  return true;
}

const RobotBody::Link& RobotBody::finger_link(int f) const {
  return *links_[static_cast<std::size_t>(finger_joints_[static_cast<std::size_t>(f)] + 1)];
}

bool RobotBody::fingers_squeeze(const btCollisionObject* object, double tol) const {
  if (finger_joints_.size() != 2 || !object) return false;
  const Link& a = finger_link(0);
  const Link& b = finger_link(1);
  if (!a.collider || !b.collider) return false;
  // The closing axis from the fingers' centres (they move apart along it as the hand opens);
  // the finger's length is its URDF link frame's z (the Panda's and the usual convention).
  const btVector3 ca = a.collider->getWorldTransform().getOrigin();
  const btVector3 cb = b.collider->getWorldTransform().getOrigin();
  btVector3 axis = cb - ca;
  if (axis.length2() < btScalar(1e-12)) return false;
  axis.normalize();
  const btVector3 length =
      (com_transform(finger_joints_[0]) * a.inertial.inverse()).getBasis().getColumn(2);
  const auto pad_touches = [&](const Link& L, const btVector3& centre, const btVector3& inward) {
    return any_contact(world_.bullet().getDispatcher(), L.collider.get(), object, tol,
                       [&](const btManifoldPoint& pt, const btVector3& on_finger) {
                         const btVector3& n = pt.m_normalWorldOnB;
                         return std::fabs(n.dot(length)) <= btScalar(kAlongFingerSinMax) &&
                                std::fabs(n.dot(inward)) >= btScalar(kClosingAxisCosMin) &&
                                (on_finger - centre).dot(inward) > 0;  // the inner half
                       });
  };
  return pad_touches(a, ca, axis) && pad_touches(b, cb, -axis);
}

void RobotBody::enable_grasp_assist(const std::string& hand_link,
                                    std::vector<btRigidBody*> candidates, bool align_elongated) {
  hand_link_ = link_index(hand_link);
  grasp_candidates_ = std::move(candidates);
  align_elongated_ = align_elongated;
}

namespace {

// The vertices of a body's convex hull pieces in its centre-of-mass frame (its box from them:
// getAabb is no use, a convex hull caches its box with the 0.04 m default margin, so a
// pencil's looks nearly as wide as it is long).
std::vector<btVector3> hull_points(const btRigidBody& body) {
  std::vector<btVector3> out;
  const btCollisionShape* shape = body.getCollisionShape();
  if (!shape->isCompound()) return out;
  const auto* compound = static_cast<const btCompoundShape*>(shape);
  for (int c = 0; c < compound->getNumChildShapes(); ++c) {
    const auto* child = compound->getChildShape(c);
    if (child->getShapeType() != CONVEX_HULL_SHAPE_PROXYTYPE) continue;
    const auto* hull = static_cast<const btConvexHullShape*>(child);
    for (int i = 0; i < hull->getNumPoints(); ++i) {
      out.push_back(compound->getChildTransform(c) * hull->getScaledPoint(i));
    }
  }
  return out;
}

struct Squeezed {
  btTransform pose;    // world, of the centre of mass
  btScalar width = 0;  // across the closing axis, in that pose
};

// Where a squeeze between flat parallel pads leaves a long body (see the header): `close_axis`
// the unit closing direction, `mid` the point midway between the fingers. Empty for bodies
// that are not long (or have no hull pieces) and for a long axis along the closing axis.
std::optional<Squeezed> squeezed_pose(const btRigidBody& body, const btVector3& close_axis,
                                      const btVector3& mid) {
  const std::vector<btVector3> points = hull_points(body);
  if (points.empty()) return std::nullopt;
  btVector3 lo = points[0], hi = points[0];
  for (const btVector3& q : points) {
    lo.setMin(q);
    hi.setMax(q);
  }
  const btVector3 extent = hi - lo;
  const int k = extent.maxAxis();
  if (extent[k] <
      btScalar(RobotBody::kElongatedRatio) * std::max(extent[(k + 1) % 3], extent[(k + 2) % 3])) {
    return std::nullopt;
  }
  const btTransform& pose = body.getCenterOfMassTransform();
  const btVector3 axis = pose.getBasis().getColumn(k);
  btVector3 flat = axis - axis.dot(close_axis) * close_axis;
  if (flat.length2() < btScalar(1e-6)) return std::nullopt;
  flat.normalize();
  const btQuaternion turn = shortestArcQuat(axis, flat);
  // Turn about the point of the axis nearest the fingers, then slide that point onto the
  // fingers' mid-plane (the pads close symmetrically onto it).
  const btVector3 o = pose.getOrigin();
  const btVector3 pivot = o + axis * axis.dot(mid - o);
  Squeezed out;
  out.pose.setBasis(btMatrix3x3(turn) * pose.getBasis());
  out.pose.setOrigin(pivot + quatRotate(turn, o - pivot) -
                     close_axis * close_axis.dot(pivot - mid));
  btScalar a = BT_LARGE_FLOAT, b = -BT_LARGE_FLOAT;
  for (const btVector3& q : points) {
    const btScalar d = (out.pose * q).dot(close_axis);
    a = std::min(a, d);
    b = std::max(b, d);
  }
  out.width = b - a;
  return out;
}

}  // namespace

double RobotBody::penetration_other_than_fingers(btCollisionObject& body) const {
  struct Deepest : btCollisionWorld::ContactResultCallback {
    const btCollisionObject* self;
    const btCollisionObject* finger_a;
    const btCollisionObject* finger_b;
    double depth = 0.0;
    btScalar addSingleResult(btManifoldPoint& pt, const btCollisionObjectWrapper* a, int, int,
                             const btCollisionObjectWrapper* b, int, int) override {
      const btCollisionObject* other =
          a->getCollisionObject() == self ? b->getCollisionObject() : a->getCollisionObject();
      if (other != finger_a && other != finger_b)
        depth = std::max(depth, -double(pt.getDistance()));
      return 0;
    }
  } cb;
  cb.self = &body;
  cb.finger_a = finger_link(0).collider.get();
  cb.finger_b = finger_link(1).collider.get();
  world_.bullet().contactTest(&body, cb);
  return cb.depth;
}

void RobotBody::release_grasp() {
  if (grasp_) world_.bullet().removeMultiBodyConstraint(grasp_.get());
  grasp_.reset();
  grasped_ = nullptr;
}

void RobotBody::update_grasp() {
  if (hand_link_ == -2) return;
  if (grasp_) {
    if (gripper_target_ > grasp_width_at_close_ + 1e-3) {
      release_grasp();
      set_gripper_target(gripper_target_);
    }
    return;
  }
  // Engage only while closing and not yet at the commanded width (something blocks the fingers).
  // "Closing" is a command narrower than the widest one since the last grasp: an open hand
  // whose fingers an object pushes apart (backing off a rim it straddles) is not a grasp.
  if (gripper_target_ >= gripper_width() - 1e-3) return;
  if (gripper_target_ > open_peak_ - kCloseCommandM) return;
  for (btRigidBody* body : grasp_candidates_) {
    if (!fingers_squeeze(body)) continue;
    const btTransform hand_com = com_transform(hand_link_);
    btTransform obj = body->getCenterOfMassTransform();
    double touched_width = gripper_width();
    if (align_elongated_) {
      const btVector3 ca = finger_link(0).collider->getWorldTransform().getOrigin();
      const btVector3 cb = finger_link(1).collider->getWorldTransform().getOrigin();
      const auto sq = squeezed_pose(*body, (cb - ca).normalized(), (ca + cb) * btScalar(0.5));
      // Only where the squared body fits between the fingers as they stand (fingers already
      // closer than that squeeze something else: a sharpened tip, an edge under the pads).
      if (sq && touched_width + 1e-3 >= sq->width) {
        // Put it there at once: through the constraint alone (its impulse bounded) the pads'
        // friction holds the pencil askew. A real squeeze turns it within a few hundredths of
        // a second, under one policy step. The fingers then close onto its width. Not where
        // the turn would push it into another body (the sharpener, the table).
        const btTransform before = obj;
        const double depth_before = penetration_other_than_fingers(*body);
        body->setCenterOfMassTransform(sq->pose);
        if (penetration_other_than_fingers(*body) > depth_before + kAlignPenetrationM) {
          body->setCenterOfMassTransform(before);
        } else {
          obj = sq->pose;
          body->setLinearVelocity(btVector3(0, 0, 0));
          body->setAngularVelocity(btVector3(0, 0, 0));
          touched_width = sq->width;
        }
      }
    }
    const btTransform obj_in_hand = hand_com.inverse() * obj;
    grasp_ = std::make_unique<btMultiBodyFixedConstraint>(
        mb_.get(), hand_link_, body, obj_in_hand.getOrigin(), btVector3(0, 0, 0),
        obj_in_hand.getBasis(), btMatrix3x3::getIdentity());
    grasp_->setMaxAppliedImpulse(btScalar(200.0 * world_.dt()));
    world_.bullet().addMultiBodyConstraint(grasp_.get());
    grasped_ = body;
    grasp_width_at_close_ = gripper_target_;
    open_peak_ = gripper_target_;  // the next grasp needs the hand opened and closed again
    held_width_ = touched_width;
    set_gripper_target(gripper_target_);
    return;
  }
}

}  // namespace gendp::sim
