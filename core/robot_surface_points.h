#pragma once
// Fixed point sets on a robot's link surfaces, sampled once at init and posed per step.
//
// Two uses in the semantic field (spec §1 items 5 and 9):
//  - gripper points: N points on the gripper links with a fixed share per link (Panda:
//    left finger 20 %, right finger 20 %, hand 60 %); they are appended to the policy's cloud;
//  - the dense robot cloud over every link with geometry, against which observed points
//    closer than 1 cm are dropped.
//
// Sampling (deterministic, the same points on every run and platform): a link's geometry is
// load_link_mesh() (all its visuals in the link frame). Within a link, point k takes the
// uint32 elements 3k, 3k + 1, 3k + 2 of Philox stream (seed, surface_stream_of(link name)) as
// u = (w + 0.5) / 2^32: u0 picks a triangle by area (inverse CDF over the cumulative areas in
// double), (u1, u2) a point on it, p = (1 - sqrt(u1)) a + sqrt(u1) (1 - u2) b + sqrt(u1) u2 c
// (uniform by area). Only IEEE +, *, / and sqrt are used, all correctly rounded, so the
// points are bit-identical across platforms. Counts per link are split by the largest
// remainder method (they sum exactly to the total): by the configured shares for the gripper,
// by surface area for the dense cloud.
//
// Per step, to_world() writes R_link p + t_link (float) for every point into caller SoA
// buffers, segment by segment in the stored order; it allocates nothing. For a RobotSet all
// arms must use this sampler's model; arm a's points come after arm a - 1's.
//
// Errors at init (InitError): a gripper link that is not in the URDF (names the link and the
// file), a gripper link without geometry, a config that does not validate.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/robot_model.h"
#include "core/step_status.h"
#include "kernels/geometry.h"

namespace gendp {

struct LinkShare {
  std::string link;
  double fraction = 0;
};

struct GripperSamplingConfig {
  std::int64_t num_points = 400;  // per arm
  std::vector<LinkShare> links = {
      {"panda_leftfinger", 0.2}, {"panda_rightfinger", 0.2}, {"panda_hand", 0.6}};
  std::uint64_t seed = 0;
  // InitError naming the field: num_points >= 1, at least one link, unique non-empty names,
  // fractions finite and > 0 summing to 1 within 1e-6.
  void validate() const;
};

struct RobotCloudConfig {
  // Points per square metre of link surface; used when total_points == 0. 20000/m2 puts a
  // sample within 1 cm of 99.8 % of the surface (1 - exp(-density pi r^2)).
  double points_per_m2 = 20000;
  std::int64_t total_points = 0;  // > 0: exactly this many points over all links
  std::uint64_t seed = 1;
  // InitError naming the field: points_per_m2 finite and > 0 (when used), total_points >= 0,
  // and no more than kMaxRobotCloudPoints.
  void validate() const;
};

inline constexpr std::int64_t kMaxRobotCloudPoints = std::int64_t{1} << 24;

class RobotSurfacePoints {
 public:
  struct Segment {
    int link = 0;
    std::int64_t begin = 0, count = 0;
  };

  static RobotSurfacePoints sample_gripper(const RobotModel& model,
                                           const GripperSamplingConfig& config);
  static RobotSurfacePoints sample_robot_cloud(const RobotModel& model,
                                               const RobotCloudConfig& config);

  std::int64_t size() const { return static_cast<std::int64_t>(x_.size()); }
  int num_links_of_model() const { return num_links_; }
  // Points in their link frames, and which link each run of points belongs to.
  kernels::PointsView local_points() const { return {x_.data(), y_.data(), z_.data(), size()}; }
  std::span<const Segment> segments() const { return segments_; }

  // out.n must equal size() (kBadInput otherwise; out untouched). No allocation.
  StepStatus to_world(const RobotData& data, kernels::PointsSpan out) const;
  // out.n must equal size() * num_arms.
  StepStatus to_world(const RobotSetData& data, kernels::PointsSpan out) const;

 private:
  RobotSurfacePoints() = default;
  void append_link(const RobotModel& model, int link, const TriangleMesh& mesh, std::int64_t count,
                   std::uint64_t seed);

  int num_links_ = 0;
  std::vector<float> x_, y_, z_;
  std::vector<Segment> segments_;
};

// The Philox stream of a link: FNV-1a (64-bit) of its name, so a link keeps its points when
// other links are added or reordered.
std::uint64_t surface_stream_of(const std::string& link_name);

}  // namespace gendp
