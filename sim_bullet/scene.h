#pragma once
// A task scene: a sim::World (table top at z = 0, fixed step) plus rigid objects built from
// compound descriptions (boxes, spheres, z-cylinders, z-capsules, convex hulls at local poses).
//
// Every object keeps two frames: its *object frame* (the frame its pieces are described in,
// e.g. the mug's bottom centre) and Bullet's centre-of-mass frame, which PhysicsScene places at the
// compound's principal axes so that the inertia is exact for the pieces' volumes (uniform
// density) rather than Bullet's bounding-box estimate. pose() always returns the object frame.
//
// Determinism: a PhysicsScene built with the same config and the same add_object calls in the same
// order, stepped the same number of times, is bit-identical (World's contract; no clocks,
// no threads, no random numbers in here).
//
// Errors (gendp::InitError naming the object and field): an object with no pieces, a
// non-finite or non-positive size, a convex hull with fewer than 4 points, negative mass,
// friction or restitution not finite / negative, a duplicate object name.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_bullet/world.h"

class btCollisionShape;
class btCompoundShape;
class btDefaultMotionState;
class btRigidBody;

namespace gendp::sim {

struct ShapePiece {
  enum class Kind { kBox, kSphere, kCylinderZ, kCapsuleZ, kConvexHull };
  Kind kind = Kind::kBox;
  // kBox: half extents; kSphere: {radius, -, -}; kCylinderZ / kCapsuleZ: {radius, half height
  // (of the straight part for a capsule), -}.
  std::array<double, 3> size = {0.0, 0.0, 0.0};
  std::vector<std::array<double, 3>> points;  // kConvexHull, in the piece frame
  BodyPose local;                             // piece frame in the object frame
};

struct RigidSpec {
  std::vector<ShapePiece> pieces;
  double mass = 0.1;  // kg; 0 = static (fixed to the world)
  double friction = 0.8;
  double restitution = 0.0;
  double rolling_friction = 0.0;
  double spinning_friction = 0.0;
  // When set, the COM frame is the object frame shifted to this point (axes kept) and the
  // inertia is Bullet's compound estimate; otherwise both come from the pieces' volumes.
  std::optional<std::array<double, 3>> centre_of_mass;
  // Floor on each principal inertia (kg m^2). A pencil's true inertia about its axis (~1e-7)
  // makes the single-precision contact solver pump energy into rolling at 250 Hz; 1e-6 keeps
  // it at rest and barely changes how it moves when carried.
  double min_inertia = 1e-6;
};

struct PhysicsSceneConfig {
  WorldConfig world;  // step_hz must be a multiple of 50 for the 50 Hz controller
};

using ObjectId = std::int32_t;

class PhysicsScene {
 public:
  explicit PhysicsScene(const PhysicsSceneConfig& config = {});
  ~PhysicsScene();
  PhysicsScene(const PhysicsScene&) = delete;
  PhysicsScene& operator=(const PhysicsScene&) = delete;

  ObjectId add_object(const std::string& name, const RigidSpec& spec, const BodyPose& pose);
  int num_objects() const { return static_cast<int>(objects_.size()); }
  ObjectId find(const std::string& name) const;  // InitError if unknown
  const std::string& name(ObjectId id) const;

  BodyPose pose(ObjectId id) const;  // object frame in the world
  std::array<double, 3> linear_velocity(ObjectId id) const;
  std::array<double, 3> angular_velocity(ObjectId id) const;
  void set_pose(ObjectId id, const BodyPose& pose);  // teleport, zero velocity
  btRigidBody* rigid_body(ObjectId id);
  // True when the two objects have a contact point at distance <= tol (after the last step).
  bool in_contact(ObjectId a, ObjectId b, double tol = 1e-3) const;
  std::vector<btRigidBody*> dynamic_bodies();

  World& world() { return *world_; }
  const World& world() const { return *world_; }
  void step(std::int64_t n = 1) { world_->step(n); }

 private:
  struct Object;
  const Object& object(ObjectId id) const;

  std::unique_ptr<World> world_;
  std::vector<std::unique_ptr<Object>> objects_;
};

}  // namespace gendp::sim
