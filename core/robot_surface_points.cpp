#include "core/robot_surface_points.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/init_error.h"
#include "kernels/philox.h"

namespace gendp {
namespace {

// Largest remainder split of `total` over non-negative weights (ties -> lower index).
std::vector<std::int64_t> split_counts(std::int64_t total, const std::vector<double>& weights) {
  const double sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  std::vector<std::int64_t> counts(weights.size(), 0);
  if (sum <= 0) return counts;
  std::vector<double> remainder(weights.size());
  std::int64_t assigned = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double exact = static_cast<double>(total) * weights[i] / sum;
    counts[i] = static_cast<std::int64_t>(std::floor(exact));
    remainder[i] = exact - static_cast<double>(counts[i]);
    assigned += counts[i];
  }
  std::vector<std::size_t> order(weights.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
  for (std::size_t k = 0; assigned < total && k < order.size(); ++k) {
    if (weights[order[k]] > 0) {
      ++counts[order[k]];
      ++assigned;
    }
  }
  return counts;
}

double triangle_area(const TriangleMesh& mesh, const std::array<std::int32_t, 3>& t) {
  const auto& a = mesh.vertices[t[0]];
  const auto& b = mesh.vertices[t[1]];
  const auto& c = mesh.vertices[t[2]];
  const double u[3] = {double{b[0]} - a[0], double{b[1]} - a[1], double{b[2]} - a[2]};
  const double v[3] = {double{c[0]} - a[0], double{c[1]} - a[1], double{c[2]} - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

double unit_of(std::uint32_t w) {
  return (static_cast<double>(w) + 0.5) * 0x1p-32;
}

}  // namespace

std::uint64_t surface_stream_of(const std::string& link_name) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : link_name) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void GripperSamplingConfig::validate() const {
  if (num_points < 1) throw InitError("gripper sampling: num_points must be >= 1");
  if (links.empty()) throw InitError("gripper sampling: links is empty");
  double sum = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const LinkShare& s = links[i];
    if (s.link.empty())
      throw InitError("gripper sampling: links[" + std::to_string(i) + "] has no name");
    if (!std::isfinite(s.fraction) || s.fraction <= 0) {
      throw InitError("gripper sampling: links['" + s.link + "'].fraction must be finite and > 0");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (links[j].link == s.link) {
        throw InitError("gripper sampling: link '" + s.link + "' listed twice");
      }
    }
    sum += s.fraction;
  }
  if (std::abs(sum - 1.0) > 1e-6) {
    throw InitError("gripper sampling: link fractions sum to " + std::to_string(sum) + ", not 1");
  }
}

void RobotCloudConfig::validate() const {
  if (total_points < 0 || total_points > kMaxRobotCloudPoints) {
    throw InitError("robot cloud: total_points must be in [0, " +
                    std::to_string(kMaxRobotCloudPoints) + "]");
  }
  if (total_points == 0 && (!std::isfinite(points_per_m2) || points_per_m2 <= 0)) {
    throw InitError("robot cloud: points_per_m2 must be finite and > 0");
  }
}

void RobotSurfacePoints::append_link(const RobotModel& model, int link, const TriangleMesh& mesh,
                                     std::int64_t count, std::uint64_t seed) {
  if (count <= 0) return;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    total += triangle_area(mesh, mesh.triangles[t]);
    cumulative[t] = total;
  }
  if (!(total > 0)) {
    throw InitError("robot '" + model.source() + "': link '" + model.link_name(link) +
                    "' has no surface area to sample");
  }
  std::vector<std::uint32_t> words(static_cast<std::size_t>(count) * 3);
  kernels::philox_uint32(seed, surface_stream_of(model.link_name(link)), 0, words);
  segments_.push_back({link, size(), count});
  for (std::int64_t k = 0; k < count; ++k) {
    const double target = unit_of(words[3 * k]) * total;
    std::size_t t = static_cast<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
    t = std::min(t, cumulative.size() - 1);  // (target < total; guards rounding only)
    const auto& tri = mesh.triangles[t];
    const double s = std::sqrt(unit_of(words[3 * k + 1]));
    const double u2 = unit_of(words[3 * k + 2]);
    const double wa = 1.0 - s, wb = s * (1.0 - u2), wc = s * u2;
    const auto& a = mesh.vertices[tri[0]];
    const auto& b = mesh.vertices[tri[1]];
    const auto& c = mesh.vertices[tri[2]];
    x_.push_back(static_cast<float>(wa * a[0] + wb * b[0] + wc * c[0]));
    y_.push_back(static_cast<float>(wa * a[1] + wb * b[1] + wc * c[1]));
    z_.push_back(static_cast<float>(wa * a[2] + wb * b[2] + wc * c[2]));
  }
}

RobotSurfacePoints RobotSurfacePoints::sample_gripper(const RobotModel& model,
                                                      const GripperSamplingConfig& config) {
  config.validate();
  std::vector<int> links;
  std::vector<double> shares;
  for (const LinkShare& s : config.links) {
    links.push_back(model.require_link(s.link, "a gripper sampling link"));
    shares.push_back(s.fraction);
  }
  const std::vector<std::int64_t> counts = split_counts(config.num_points, shares);
  RobotSurfacePoints out;
  out.num_links_ = model.num_links();
  for (std::size_t i = 0; i < links.size(); ++i) {
    const TriangleMesh mesh = load_link_mesh(model, links[i]);
    if (mesh.triangles.empty()) {
      throw InitError("robot '" + model.source() + "': gripper link '" + config.links[i].link +
                      "' has no visual geometry to sample");
    }
    out.append_link(model, links[i], mesh, counts[i], config.seed);
  }
  return out;
}

RobotSurfacePoints RobotSurfacePoints::sample_robot_cloud(const RobotModel& model,
                                                          const RobotCloudConfig& config) {
  config.validate();
  std::vector<TriangleMesh> meshes;
  std::vector<double> areas;
  for (int l = 0; l < model.num_links(); ++l) {
    meshes.push_back(load_link_mesh(model, l));
    areas.push_back(meshes.back().surface_area());
  }
  const double total_area = std::accumulate(areas.begin(), areas.end(), 0.0);
  if (!(total_area > 0)) {
    throw InitError("robot '" + model.source() + "': no link has visual geometry to sample");
  }
  std::int64_t total = config.total_points;
  if (total == 0) {
    const double n = std::ceil(config.points_per_m2 * total_area);
    if (n > static_cast<double>(kMaxRobotCloudPoints)) {
      throw InitError("robot cloud: points_per_m2 x surface area (" + std::to_string(total_area) +
                      " m2) is over " + std::to_string(kMaxRobotCloudPoints) + " points");
    }
    total = static_cast<std::int64_t>(n);
  }
  const std::vector<std::int64_t> counts = split_counts(total, areas);
  RobotSurfacePoints out;
  out.num_links_ = model.num_links();
  for (int l = 0; l < model.num_links(); ++l)
    out.append_link(model, l, meshes[l], counts[l], config.seed);
  return out;
}

StepStatus RobotSurfacePoints::to_world(const RobotData& data, kernels::PointsSpan out) const {
  if (out.n != size()) return {StepCode::kBadInput, "robot surface points: output size"};
  if (static_cast<int>(data.link_world.size()) != num_links_) {
    return {StepCode::kBadInput, "robot surface points: RobotData of another model"};
  }
  for (const Segment& s : segments_) {
    const Eigen::Isometry3d& pose = data.link_world[s.link];
    const Eigen::Matrix3f r = pose.linear().cast<float>();
    const Eigen::Vector3f t = pose.translation().cast<float>();
    for (std::int64_t i = s.begin; i < s.begin + s.count; ++i) {
      const float px = x_[i], py = y_[i], pz = z_[i];
      out.x[i] = r(0, 0) * px + r(0, 1) * py + r(0, 2) * pz + t.x();
      out.y[i] = r(1, 0) * px + r(1, 1) * py + r(1, 2) * pz + t.y();
      out.z[i] = r(2, 0) * px + r(2, 1) * py + r(2, 2) * pz + t.z();
    }
  }
  return StepStatus::success();
}

StepStatus RobotSurfacePoints::to_world(const RobotSetData& data, kernels::PointsSpan out) const {
  const auto arms = static_cast<std::int64_t>(data.arms.size());
  if (out.n != size() * arms) return {StepCode::kBadInput, "robot surface points: output size"};
  for (std::int64_t a = 0; a < arms; ++a) {
    const std::int64_t off = a * size();
    const StepStatus s = to_world(data.arms[a], {out.x + off, out.y + off, out.z + off, size()});
    if (!s.ok()) return s;
  }
  return StepStatus::success();
}

}  // namespace gendp
