#include "sim_bullet/task.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "core/init_error.h"
#include "sim_bullet/task_hang_mug.h"
#include "sim_bullet/task_insert_pencil.h"

namespace gendp::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  // Portable: 53 random bits to [0, 1) (std::uniform_real_distribution is not specified
  // bit-for-bit across standard libraries).
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

}  // namespace

void TaskConfig::validate() const {
  if (split != "train" && split != "test") {
    throw InitError("sim::TaskConfig: split must be 'train' or 'test', got '" + split + "'");
  }
  if (fixture != "train" && fixture != "test") {
    throw InitError("sim::TaskConfig: fixture must be 'train' or 'test', got '" + fixture + "'");
  }
  const double r = physics_hz / 50.0;
  if (!std::isfinite(physics_hz) || physics_hz < 240.0 || std::fabs(r - std::round(r)) > 1e-9) {
    throw InitError("sim::TaskConfig: physics_hz must be a multiple of 50 and >= 240, got " +
                    std::to_string(physics_hz));
  }
  if (object_yaw != "default" && object_yaw != "full") {
    throw InitError("sim::TaskConfig: object_yaw must be 'default' or 'full', got '" + object_yaw +
                    "'");
  }
  if (max_steps < 1) {
    throw InitError("sim::TaskConfig: max_steps must be >= 1, got " + std::to_string(max_steps));
  }
}

std::string default_robot_urdf() {
  namespace fs = std::filesystem;
  // sim_bullet/task.cpp -> repository root.
  const fs::path root = fs::path(__FILE__).parent_path().parent_path();
  return (root / "assets" / "robots" / "panda" / "panda.urdf").string();
}

Task::Task(const TaskConfig& config) : config_(config) {
  config_.validate();
  if (config_.robot_urdf.empty()) config_.robot_urdf = default_robot_urdf();
}

Task::~Task() {
  // Controller and robot reference the scene's world: drop them first.
  controller_.reset();
  robot_.reset();
  scene_.reset();
}

BodyPose Task::base_pose() const {
  BodyPose p;
  p.position = {-0.5, 0.0, 0.0};
  return p;
}

bool YawRange::full_circle() const {
  return max - min >= 2 * kPi - 1e-12;
}

std::string YawRange::text() const {
  const double deg = 180.0 / kPi;
  return "[" + std::to_string(std::lround(min * deg)) + ", " +
         std::to_string(std::lround(max * deg)) + ") deg";
}

YawRange Task::default_yaw_range() const {
  return {-kPi, kPi};
}

YawRange Task::yaw_range() const {
  return config_.object_yaw == "full" ? YawRange{-kPi, kPi} : default_yaw_range();
}

std::vector<double> Task::home_configuration() const {
  return {0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398};
}

void Task::reset(std::uint64_t seed, const std::string& instance) {
  const std::vector<std::string> ids = instances(config_.split);
  std::mt19937_64 rng(seed);
  TaskRandomization r;
  r.seed = seed;
  // Fixed draw order: instance, x, y, yaw, then the render jitter.
  const std::size_t pick = static_cast<std::size_t>(rng() % ids.size());
  if (instance.empty()) {
    r.instance = ids[pick];
  } else {
    std::vector<std::string> all = instances("train");
    for (const auto& id : instances("test")) all.push_back(id);
    if (std::find(all.begin(), all.end(), instance) == all.end()) {
      std::string known;
      for (const auto& id : all) known += (known.empty() ? "" : ", ") + id;
      throw InitError(std::string("sim::Task ") + name() + ": unknown instance '" + instance +
                      "' (known: " + known + ")");
    }
    r.instance = instance;
  }
  const SpawnArea area = spawn_area();
  r.object_xy = {uniform(rng, area.x_min, area.x_max), uniform(rng, area.y_min, area.y_max)};
  const YawRange yaw = yaw_range();
  r.object_yaw = uniform(rng, yaw.min, yaw.max);
  if (r.object_yaw >= kPi) r.object_yaw -= 2 * kPi;  // a window across +-pi, wrapped
  if (r.object_yaw < -kPi) r.object_yaw += 2 * kPi;
  const double az = uniform(rng, -kPi, kPi), el = uniform(rng, 0.6, 1.3);
  r.render.light_direction = {-std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az),
                              -std::sin(el)};
  r.render.light_intensity = uniform(rng, 0.8, 1.2);
  r.render.ambient = uniform(rng, 0.2, 0.4);
  for (double& c : r.render.colour_scale) c = uniform(rng, 0.9, 1.1);
  rand_ = r;

  controller_.reset();
  robot_.reset();
  scene_.reset();
  PhysicsSceneConfig sc;
  sc.world.step_hz = config_.physics_hz;
  scene_ = std::make_unique<PhysicsScene>(sc);
  RobotBodyConfig rc;
  rc.urdf_path = config_.robot_urdf;
  base_ = base_pose();
  rc.base_pose = base_;
  robot_ = std::make_unique<RobotBody>(scene_->world(), rc);
  robot_->reset_arm(home_configuration());
  build_objects(rand_);
  if (config_.grasp_assist) {
    robot_->enable_grasp_assist("panda_hand", scene_->dynamic_bodies(),
                                config_.grasp_assist_aligns);
  }
  ArmControllerConfig cc;
  controller_ = std::make_unique<ArmController>(*scene_, *robot_, config_.robot_urdf, cc);
  steps_ = 0;
}

bool Task::step(const Action10& action) {
  if (done()) return false;
  controller_->apply(action);
  ++steps_;
  return true;
}

std::unique_ptr<Task> make_task(const std::string& name, const TaskConfig& config) {
  if (name == "hang_mug") return std::make_unique<HangMugTask>(config);
  if (name == "insert_pencil") return std::make_unique<InsertPencilTask>(config);
  std::string known;
  for (const auto& n : task_names()) known += (known.empty() ? "" : ", ") + n;
  throw InitError("sim: unknown task '" + name + "' (known: " + known + ")");
}

std::vector<std::string> task_names() {
  return {"hang_mug", "insert_pencil"};
}

bool hang_mug_success(const Eigen::Vector3d& mug, const Eigen::Vector3d& holder) {
  const double h = mug.z();
  const double dxy = std::hypot(mug.x() - holder.x(), mug.y() - holder.y());
  return h > 0.1 && h < 0.3 && dxy < 0.1;
}

bool insert_pencil_success(const Eigen::Vector3d& pencil, const Eigen::Vector3d& pencil_axis,
                           const Eigen::Vector3d& hole_axis) {
  if (!(pencil.z() > 0.05)) return false;
  const Eigen::Vector2d a = pencil_axis.head<2>(), b = hole_axis.head<2>();
  const double na = a.norm(), nb = b.norm();
  if (!(na > 1e-9) || !(nb > 1e-9)) return false;
  return std::fabs(a.dot(b) / (na * nb)) > 0.8;
}

}  // namespace gendp::sim
