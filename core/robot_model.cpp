#include "core/robot_model.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/init_error.h"

namespace gendp {
namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

std::string folder_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

bool finite_pose(const Eigen::Isometry3d& t) {
  return t.matrix().allFinite();
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InitError("robot '" + path + "': cannot open URDF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return from_urdf_string(ss.str(), path, folder_of(path));
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& source_name,
                                        const std::string& mesh_dir) {
  const std::string where = "robot '" + source_name + "': ";
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf || !urdf->getRoot()) {
    throw InitError(where +
                    "malformed URDF (urdfdom could not parse it; its reason is printed "
                    "above)");
  }
  RobotModel m;
  m.name_ = urdf->getName();
  m.source_ = source_name;

  // Depth-first preorder from the root: parents come before their children.
  std::vector<urdf::LinkConstSharedPtr> stack = {urdf->getRoot()};
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> order;  // link, parent index
  std::vector<int> stack_parent = {-1};
  while (!stack.empty()) {
    urdf::LinkConstSharedPtr link = stack.back();
    const int parent = stack_parent.back();
    stack.pop_back();
    stack_parent.pop_back();
    const int index = static_cast<int>(order.size());
    order.emplace_back(link, parent);
    // Push in reverse so the first child is visited first.
    for (auto it = link->child_links.rbegin(); it != link->child_links.rend(); ++it) {
      stack.push_back(*it);
      stack_parent.push_back(index);
    }
  }

  std::vector<urdf::JointConstSharedPtr> mimic_joints;
  std::vector<int> mimic_links;
  for (const auto& [link, parent] : order) {
    const int index = static_cast<int>(m.link_names_.size());
    m.link_names_.push_back(link->name);
    m.link_parent_.push_back(parent);
    LinkJoint lj;
    if (parent >= 0) {
      const urdf::JointConstSharedPtr j = link->parent_joint;
      lj.name = j->name;
      lj.origin = to_isometry(j->parent_to_joint_origin_transform);
      switch (j->type) {
        case urdf::Joint::FIXED:
          lj.type = JointType::kFixed;
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
          lj.type = JointType::kRevolute;
          break;
        case urdf::Joint::PRISMATIC:
          lj.type = JointType::kPrismatic;
          break;
        default:
          throw InitError(where + "joint '" + j->name +
                          "' has an unsupported type (floating, planar or unknown)");
      }
      if (lj.type != JointType::kFixed) {
        const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
        if (!axis.allFinite() || axis.norm() < 1e-9) {
          throw InitError(where + "joint '" + j->name + "' has a zero or non-finite axis");
        }
        lj.axis = axis.normalized();
        if (j->mimic) {
          lj.mimic = true;
          lj.multiplier = j->mimic->multiplier;
          lj.offset = j->mimic->offset;
          mimic_joints.push_back(j);
          mimic_links.push_back(index);
        } else {
          lj.position = static_cast<int>(m.position_names_.size());
          m.position_names_.push_back(j->name);
          m.position_link_.push_back(index);
          JointLimits lim;
          if (j->type == urdf::Joint::CONTINUOUS || !j->limits) {
            lim.lower = -std::numeric_limits<double>::infinity();
            lim.upper = std::numeric_limits<double>::infinity();
          } else {
            lim.lower = j->limits->lower;
            lim.upper = j->limits->upper;
            if (!(lim.lower <= lim.upper)) {
              throw InitError(where + "joint '" + j->name + "' has lower limit > upper limit");
            }
          }
          if (j->limits) {
            lim.velocity = j->limits->velocity;
            lim.effort = j->limits->effort;
          }
          m.limits_.push_back(lim);
        }
      }
    }
    m.link_joint_.push_back(lj);

    std::vector<LinkVisual> visuals;
    for (const auto& v : link->visual_array) {
      if (!v || !v->geometry) continue;
      LinkVisual lv;
      lv.origin = to_isometry(v->origin);
      switch (v->geometry->type) {
        case urdf::Geometry::MESH: {
          const auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(v->geometry);
          std::string file = mesh->filename;
          if (file.rfind("package://", 0) == 0) {
            throw InitError(where + "link '" + link->name + "' mesh '" + file +
                            "': package:// URIs are not supported (use a path relative to "
                            "the URDF)");
          }
          if (file.rfind("file://", 0) == 0) file = file.substr(7);
          lv.kind = LinkVisual::Kind::kMesh;
          lv.mesh_path = (!file.empty() && file.front() == '/') ? file : mesh_dir + "/" + file;
          lv.scale = {mesh->scale.x, mesh->scale.y, mesh->scale.z};
          break;
        }
        case urdf::Geometry::BOX: {
          const auto box = std::dynamic_pointer_cast<urdf::Box>(v->geometry);
          lv.kind = LinkVisual::Kind::kBox;
          lv.size = {box->dim.x, box->dim.y, box->dim.z};
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto cyl = std::dynamic_pointer_cast<urdf::Cylinder>(v->geometry);
          lv.kind = LinkVisual::Kind::kCylinder;
          lv.size = {cyl->radius, cyl->length, 0.0};
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto sph = std::dynamic_pointer_cast<urdf::Sphere>(v->geometry);
          lv.kind = LinkVisual::Kind::kSphere;
          lv.size = {sph->radius, 0.0, 0.0};
          break;
        }
      }
      visuals.push_back(lv);
    }
    m.link_visuals_.push_back(std::move(visuals));
  }

  // Mimic joints follow a position; their target must be an independent moving joint.
  for (std::size_t k = 0; k < mimic_joints.size(); ++k) {
    const std::string& target = mimic_joints[k]->mimic->joint_name;
    const int pos = m.find_position(target);
    if (pos < 0) {
      throw InitError(where + "joint '" + mimic_joints[k]->name + "' mimics '" + target +
                      "', which is not a moving, non-mimic joint of the model");
    }
    m.link_joint_[mimic_links[k]].position = pos;
  }
  return m;
}

int RobotModel::find_link(std::string_view name) const {
  for (int i = 0; i < num_links(); ++i) {
    if (link_names_[i] == name) return i;
  }
  return -1;
}

int RobotModel::require_link(std::string_view name, std::string_view what) const {
  const int i = find_link(name);
  if (i < 0) {
    throw InitError("robot '" + source_ + "': no link named '" + std::string(name) + "' (" +
                    std::string(what) + ")");
  }
  return i;
}

int RobotModel::find_position(std::string_view joint) const {
  for (int i = 0; i < num_positions(); ++i) {
    if (position_names_[i] == joint) return i;
  }
  return -1;
}

std::vector<int> RobotModel::chain_links(int link) const {
  std::vector<int> links;
  for (int l = link; l >= 0; l = link_parent_[l]) links.push_back(l);
  return {links.rbegin(), links.rend()};
}

std::vector<int> RobotModel::chain_positions(int link) const {
  std::vector<int> positions;
  for (int l : chain_links(link)) {
    const int p = l > 0 ? link_joint_[l].position : -1;
    if (p < 0) continue;
    bool seen = false;
    for (int q : positions) seen = seen || q == p;
    if (!seen) positions.push_back(p);
  }
  return positions;
}

StepStatus forward_kinematics(const RobotModel& model, const Eigen::Isometry3d& base,
                              std::span<const double> q, RobotData& data) {
  if (static_cast<int>(q.size()) != model.num_positions()) {
    return {StepCode::kBadInput, "forward_kinematics: q size != model positions"};
  }
  if (static_cast<int>(data.link_world.size()) != model.num_links()) {
    return {StepCode::kBadInput, "forward_kinematics: RobotData of another model"};
  }
  for (double v : q) {
    if (!std::isfinite(v)) return {StepCode::kNonFiniteInput, "forward_kinematics: q"};
  }
  if (!finite_pose(base)) return {StepCode::kNonFiniteInput, "forward_kinematics: base pose"};
  data.link_world[0] = base;
  for (int l = 1; l < model.num_links(); ++l) {
    const LinkJoint& j = model.link_joint(l);
    Eigen::Isometry3d t = data.link_world[model.link_parent(l)] * j.origin;
    if (j.type != JointType::kFixed) {
      const double value = j.multiplier * q[j.position] + j.offset;
      if (j.type == JointType::kRevolute) {
        t.linear() = t.linear() * Eigen::AngleAxisd(value, j.axis).toRotationMatrix();
      } else {
        t.translation() += t.linear() * (j.axis * value);
      }
    }
    data.link_world[l] = t;
  }
  return StepStatus::success();
}

Eigen::Matrix<double, 6, 1> joint_motion_column(const RobotModel& model, const RobotData& data,
                                                int joint_link,
                                                const Eigen::Vector3d& point_world) {
  Eigen::Matrix<double, 6, 1> col = Eigen::Matrix<double, 6, 1>::Zero();
  const LinkJoint& j = model.link_joint(joint_link);
  if (joint_link <= 0 || j.type == JointType::kFixed) return col;
  // The axis is the same in the joint frame before and after the motion.
  const Eigen::Isometry3d& frame = data.link_world[joint_link];
  const Eigen::Vector3d axis = frame.linear() * j.axis;
  if (j.type == JointType::kRevolute) {
    col.head<3>() = axis.cross(point_world - frame.translation()) * j.multiplier;
    col.tail<3>() = axis * j.multiplier;
  } else {
    col.head<3>() = axis * j.multiplier;
  }
  return col;
}

StepStatus frame_jacobian(const RobotModel& model, const RobotData& data, int link,
                          const Eigen::Vector3d& point_world,
                          Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> jac) {
  if (jac.cols() != model.num_positions() || link < 0 || link >= model.num_links() ||
      static_cast<int>(data.link_world.size()) != model.num_links()) {
    return {StepCode::kBadInput, "frame_jacobian: size or link index"};
  }
  jac.setZero();
  for (int l = link; l > 0; l = model.link_parent(l)) {
    const LinkJoint& j = model.link_joint(l);
    if (j.type == JointType::kFixed) continue;
    jac.col(j.position) += joint_motion_column(model, data, l, point_world);
  }
  return StepStatus::success();
}

namespace {

// Appends a closed primitive (in its own frame) to `out`.
void append_primitive(const LinkVisual& v, TriangleMesh& out) {
  std::vector<Eigen::Vector3d> verts;
  std::vector<std::array<std::int32_t, 3>> tris;
  const int n = kPrimitiveSegments;
  const double two_pi = 2.0 * std::acos(-1.0);
  if (v.kind == LinkVisual::Kind::kBox) {
    const Eigen::Vector3d h(v.size[0] / 2, v.size[1] / 2, v.size[2] / 2);
    for (int i = 0; i < 8; ++i) {
      verts.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                         (i & 4) ? h.z() : -h.z());
    }
    // Corners by bits (x = 1, y = 2, z = 4); counter-clockwise seen from outside.
    tris = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  } else if (v.kind == LinkVisual::Kind::kCylinder) {
    const double r = v.size[0], h = v.size[1] / 2;
    for (int i = 0; i < n; ++i) {
      const double a = two_pi * i / n;
      verts.emplace_back(r * std::cos(a), r * std::sin(a), -h);
      verts.emplace_back(r * std::cos(a), r * std::sin(a), h);
    }
    const int bottom = 2 * n, top = 2 * n + 1;
    verts.emplace_back(0, 0, -h);
    verts.emplace_back(0, 0, h);
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      tris.push_back({2 * i, 2 * j, 2 * j + 1});
      tris.push_back({2 * i, 2 * j + 1, 2 * i + 1});
      tris.push_back({bottom, 2 * j, 2 * i});
      tris.push_back({top, 2 * i + 1, 2 * j + 1});
    }
  } else {
    const double r = v.size[0];
    const int rings = n / 2;
    for (int i = 0; i <= rings; ++i) {
      const double polar = two_pi / 2 * i / rings;
      for (int k = 0; k < n; ++k) {
        const double a = two_pi * k / n;
        verts.emplace_back(r * std::sin(polar) * std::cos(a), r * std::sin(polar) * std::sin(a),
                           r * std::cos(polar));
      }
    }
    for (int i = 0; i < rings; ++i) {
      for (int k = 0; k < n; ++k) {
        const int a = i * n + k, b = i * n + (k + 1) % n, c = a + n, d = b + n;
        if (i > 0) tris.push_back({a, c, b});  // the pole rows have zero-area cells
        if (i + 1 < rings) tris.push_back({b, c, d});
      }
    }
  }
  const auto base = static_cast<std::int32_t>(out.vertices.size());
  for (const Eigen::Vector3d& p : verts) {
    const Eigen::Vector3d w = v.origin * p;
    out.vertices.push_back(
        {static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
  }
  for (const auto& t : tris) out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

}  // namespace

TriangleMesh load_link_mesh(const RobotModel& model, int link) {
  TriangleMesh out;
  for (const LinkVisual& v : model.link_visuals(link)) {
    if (v.kind != LinkVisual::Kind::kMesh) {
      append_primitive(v, out);
      continue;
    }
    TriangleMesh mesh;
    try {
      mesh = load_mesh_file(v.mesh_path, v.scale);
    } catch (const InitError& e) {
      throw InitError("robot '" + model.source() + "' link '" + model.link_name(link) +
                      "': " + e.what());
    }
    const auto base = static_cast<std::int32_t>(out.vertices.size());
    for (const auto& p : mesh.vertices) {
      const Eigen::Vector3d w = v.origin * Eigen::Vector3d(p[0], p[1], p[2]);
      out.vertices.push_back(
          {static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
    }
    for (const auto& t : mesh.triangles) {
      out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    }
  }
  return out;
}

RobotSet::RobotSet(std::vector<ArmPlacement> arms) : arms_(std::move(arms)) {
  if (arms_.empty()) throw InitError("robot set: no arms");
  offsets_.push_back(0);
  for (std::size_t a = 0; a < arms_.size(); ++a) {
    if (!arms_[a].model) throw InitError("robot set: arm '" + arms_[a].name + "' has no model");
    if (!finite_pose(arms_[a].base)) {
      throw InitError("robot set: arm '" + arms_[a].name + "' base pose is not finite");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (arms_[b].name == arms_[a].name) {
        throw InitError("robot set: two arms named '" + arms_[a].name + "'");
      }
    }
    offsets_.push_back(offsets_.back() + arms_[a].model->num_positions());
  }
}

RobotSetData::RobotSetData(const RobotSet& set) {
  arms.reserve(set.num_arms());
  for (int a = 0; a < set.num_arms(); ++a) arms.emplace_back(set.model(a));
}

StepStatus forward_kinematics(const RobotSet& set, std::span<const double> q, RobotSetData& data) {
  if (static_cast<int>(q.size()) != set.num_positions() ||
      static_cast<int>(data.arms.size()) != set.num_arms()) {
    return {StepCode::kBadInput, "forward_kinematics: q size != robot set positions"};
  }
  for (int a = 0; a < set.num_arms(); ++a) {
    const StepStatus s =
        forward_kinematics(set.model(a), set.base(a), set.arm_positions(q, a), data.arms[a]);
    if (!s.ok()) return s;
  }
  return StepStatus::success();
}

}  // namespace gendp
