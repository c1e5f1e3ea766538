#include "core/robot_surface_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "kernels/philox.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/robot_test_assets.h"
#include "tests/support/test_data.h"

namespace gendp {
namespace {

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

using V3 = Eigen::Vector3d;

V3 vertex(const TriangleMesh& m, std::int32_t i) {
  return {m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]};
}

// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_distance(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double distance_to_mesh(const V3& p, const TriangleMesh& m, int* nearest = nullptr) {
  double best = 1e30;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const double d =
        point_triangle_distance(p, vertex(m, tri[0]), vertex(m, tri[1]), vertex(m, tri[2]));
    if (d < best) {
      best = d;
      if (nearest) *nearest = static_cast<int>(t);
    }
  }
  return best;
}

double triangle_area(const TriangleMesh& m, const std::array<std::int32_t, 3>& t) {
  return 0.5 * (vertex(m, t[1]) - vertex(m, t[0])).cross(vertex(m, t[2]) - vertex(m, t[0])).norm();
}

class PandaSurface : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(test::panda_urdf_path());
};

TEST_F(PandaSurface, GripperSplitIsTwentyTwentySixty) {
  const RobotSurfacePoints g = RobotSurfacePoints::sample_gripper(model, {});
  ASSERT_EQ(g.size(), 400);
  ASSERT_EQ(g.segments().size(), 3u);
  EXPECT_EQ(model.link_name(g.segments()[0].link), "panda_leftfinger");
  EXPECT_EQ(model.link_name(g.segments()[1].link), "panda_rightfinger");
  EXPECT_EQ(model.link_name(g.segments()[2].link), "panda_hand");
  EXPECT_EQ(g.segments()[0].count, 80);
  EXPECT_EQ(g.segments()[1].count, 80);
  EXPECT_EQ(g.segments()[2].count, 240);
  // Largest remainder: 101 points at 0.2/0.2/0.6 -> 20.2/20.2/60.6 -> 20/20/61.
  GripperSamplingConfig odd;
  odd.num_points = 101;
  const RobotSurfacePoints o = RobotSurfacePoints::sample_gripper(model, odd);
  EXPECT_EQ(o.segments()[0].count, 20);
  EXPECT_EQ(o.segments()[1].count, 20);
  EXPECT_EQ(o.segments()[2].count, 61);
  // Configurable per link: the hand alone.
  GripperSamplingConfig hand_only;
  hand_only.links = {{"panda_hand", 1.0}};
  hand_only.num_points = 10;
  EXPECT_EQ(RobotSurfacePoints::sample_gripper(model, hand_only).segments()[0].count, 10);
}

TEST_F(PandaSurface, SamplingIsDeterministicAndFollowsTheDocumentedRecipe) {
  const RobotSurfacePoints a = RobotSurfacePoints::sample_gripper(model, {});
  const RobotSurfacePoints b = RobotSurfacePoints::sample_gripper(model, {});
  const kernels::PointsView pa = a.local_points(), pb = b.local_points();
  EXPECT_EQ(std::memcmp(pa.x, pb.x, 4 * pa.n), 0);
  EXPECT_EQ(std::memcmp(pa.y, pb.y, 4 * pa.n), 0);
  EXPECT_EQ(std::memcmp(pa.z, pb.z, 4 * pa.n), 0);
  GripperSamplingConfig other;
  other.seed = 99;
  const RobotSurfacePoints c = RobotSurfacePoints::sample_gripper(model, other);
  EXPECT_NE(std::memcmp(pa.x, c.local_points().x, 4 * pa.n), 0);

  // Recompute the hand's points from the header's description.
  const RobotSurfacePoints::Segment hand = a.segments()[2];
  const TriangleMesh mesh = load_link_mesh(model, hand.link);
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& t : mesh.triangles) cumulative.push_back(total += triangle_area(mesh, t));
  std::vector<std::uint32_t> w(3 * hand.count);
  kernels::philox_uint32(0, surface_stream_of("panda_hand"), 0, w);
  const auto unit = [](std::uint32_t x) { return (x + 0.5) / 4294967296.0; };
  for (std::int64_t k = 0; k < hand.count; ++k) {
    const double target = unit(w[3 * k]) * total;
    std::size_t t = 0;
    while (t + 1 < cumulative.size() && cumulative[t] <= target) ++t;
    const auto& tri = mesh.triangles[t];
    const double s = std::sqrt(unit(w[3 * k + 1])), u2 = unit(w[3 * k + 2]);
    const V3 p = (1 - s) * vertex(mesh, tri[0]) + s * (1 - u2) * vertex(mesh, tri[1]) +
                 s * u2 * vertex(mesh, tri[2]);
    const std::int64_t i = hand.begin + k;
    EXPECT_EQ(pa.x[i], static_cast<float>(p.x())) << k;
    EXPECT_EQ(pa.y[i], static_cast<float>(p.y())) << k;
    EXPECT_EQ(pa.z[i], static_cast<float>(p.z())) << k;
  }
}

TEST_F(PandaSurface, PointsLieOnTheirLinkSurfaces) {
  RobotCloudConfig cloud_config;
  cloud_config.total_points = 3000;
  for (const RobotSurfacePoints& set :
       {RobotSurfacePoints::sample_gripper(model, {}),
        RobotSurfacePoints::sample_robot_cloud(model, cloud_config)}) {
    const kernels::PointsView p = set.local_points();
    for (const auto& seg : set.segments()) {
      const TriangleMesh mesh = load_link_mesh(model, seg.link);
      for (std::int64_t i = seg.begin; i < seg.begin + seg.count; ++i) {
        ASSERT_LT(distance_to_mesh({p.x[i], p.y[i], p.z[i]}, mesh), 1e-6)
            << model.link_name(seg.link) << " point " << i;
      }
    }
  }
}

TEST_F(PandaSurface, SamplingIsAreaProportional) {
  // Across links: the dense cloud's counts are total * area share, to within one point.
  RobotCloudConfig config;
  config.total_points = 20000;
  const RobotSurfacePoints cloud = RobotSurfacePoints::sample_robot_cloud(model, config);
  ASSERT_EQ(cloud.size(), 20000);
  double total_area = 0;
  std::vector<double> areas(model.num_links());
  for (int l = 0; l < model.num_links(); ++l)
    total_area += areas[l] = load_link_mesh(model, l).surface_area();
  std::int64_t seen = 0;
  for (const auto& seg : cloud.segments()) {
    EXPECT_LT(std::abs(seg.count - 20000 * areas[seg.link] / total_area), 1.0);
    seen += seg.count;
  }
  EXPECT_EQ(seen, 20000);
  // Density form: ceil(points_per_m2 * area).
  RobotCloudConfig density;
  density.points_per_m2 = 5000;
  EXPECT_EQ(RobotSurfacePoints::sample_robot_cloud(model, density).size(),
            static_cast<std::int64_t>(std::ceil(5000 * total_area)));

  // Within a link: points per triangle of the hand match the area shares (binomial, 5 sigma)
  // and the chi-square statistic is near its degrees of freedom.
  GripperSamplingConfig hand_only;
  hand_only.links = {{"panda_hand", 1.0}};
  hand_only.num_points = 40000;
  const RobotSurfacePoints hand = RobotSurfacePoints::sample_gripper(model, hand_only);
  const TriangleMesh mesh = load_link_mesh(model, hand.segments()[0].link);
  std::vector<int> counts(mesh.triangles.size(), 0);
  const kernels::PointsView p = hand.local_points();
  for (std::int64_t i = 0; i < p.n; ++i) {
    int t = -1;
    distance_to_mesh({p.x[i], p.y[i], p.z[i]}, mesh, &t);
    ++counts[t];
  }
  const double area = mesh.surface_area();
  double chi2 = 0;
  int dof = -1;
  for (std::size_t t = 0; t < counts.size(); ++t) {
    const double share = triangle_area(mesh, mesh.triangles[t]) / area;
    const double expected = p.n * share;
    EXPECT_LT(std::abs(counts[t] - expected), 5 * std::sqrt(expected * (1 - share)) + 2) << t;
    if (expected > 0) {
      chi2 += (counts[t] - expected) * (counts[t] - expected) / expected;
      ++dof;
    }
  }
  EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof)) << "dof " << dof;
}

TEST_F(PandaSurface, DefaultRobotCloudCoversTheSurfaceAtOneCentimetre) {
  // The header promises a cloud point within 1 cm of 99.8 % of the surface at 20000 / m2;
  // check with independent surface points (another seed), link by link.
  const RobotSurfacePoints cloud = RobotSurfacePoints::sample_robot_cloud(model, {});
  RobotCloudConfig probe_config;
  probe_config.total_points = 4000;
  probe_config.seed = 12345;
  const RobotSurfacePoints probe = RobotSurfacePoints::sample_robot_cloud(model, probe_config);
  const kernels::PointsView c = cloud.local_points(), p = probe.local_points();
  int covered = 0;
  for (const auto& ps : probe.segments()) {
    for (const auto& cs : cloud.segments()) {
      if (cs.link != ps.link) continue;
      for (std::int64_t i = ps.begin; i < ps.begin + ps.count; ++i) {
        for (std::int64_t j = cs.begin; j < cs.begin + cs.count; ++j) {
          const float dx = p.x[i] - c.x[j], dy = p.y[i] - c.y[j], dz = p.z[i] - c.z[j];
          if (dx * dx + dy * dy + dz * dz <= 1e-4f) {
            ++covered;
            break;
          }
        }
      }
    }
  }
  const double fraction = static_cast<double>(covered) / probe.size();
  std::printf("[ robot cloud ] %lld points; %.2f %% of the surface within 1 cm\n",
              static_cast<long long>(cloud.size()), 100 * fraction);
  EXPECT_GE(fraction, 0.99);
}

TEST_F(PandaSurface, ToWorldAppliesTheLinkPoses) {
  std::mt19937 rng(5);
  std::vector<double> q(test::kPandaReady.begin(), test::kPandaReady.end());
  q[0] = 0.4;
  q[3] = -1.9;
  q[7] = 0.035;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = V3(0.1, -0.3, 0.02);
  RobotData data(model);
  ASSERT_TRUE(forward_kinematics(model, base, q, data).ok());
  const RobotSurfacePoints g = RobotSurfacePoints::sample_gripper(model, {});
  test::Cloud world(g.size());
  ASSERT_TRUE(g.to_world(data, world.span()).ok());
  const kernels::PointsView local = g.local_points();
  for (const auto& seg : g.segments()) {
    const TriangleMesh mesh = load_link_mesh(model, seg.link);
    for (std::int64_t i = seg.begin; i < seg.begin + seg.count; ++i) {
      const V3 expect = data.link_world[seg.link] * V3(local.x[i], local.y[i], local.z[i]);
      EXPECT_LT((V3(world.x[i], world.y[i], world.z[i]) - expect).norm(), 2e-6);
      // And the posed point is on the posed mesh: back in the link frame, on the surface.
      const V3 back = data.link_world[seg.link].inverse() * V3(world.x[i], world.y[i], world.z[i]);
      EXPECT_LT(distance_to_mesh(back, mesh), 3e-6);
    }
  }
  // The fingers open symmetrically about the TCP: their point centroids are +-y_hand apart.
  const int hand = model.find_link("panda_hand");
  V3 left = V3::Zero(), right = V3::Zero();
  for (std::int64_t i = 0; i < 80; ++i) left += V3(world.x[i], world.y[i], world.z[i]) / 80;
  for (std::int64_t i = 80; i < 160; ++i) right += V3(world.x[i], world.y[i], world.z[i]) / 80;
  const V3 l_hand = data.link_world[hand].inverse() * left;
  const V3 r_hand = data.link_world[hand].inverse() * right;
  EXPECT_NEAR(l_hand.y(), 0.035 + 0.009, 2e-3);
  EXPECT_NEAR(r_hand.y(), -(0.035 + 0.009), 2e-3);
  test::Cloud wrong(g.size() - 1);
  EXPECT_EQ(g.to_world(data, wrong.span()).code, StepCode::kBadInput);
}

TEST_F(PandaSurface, HundredStepsOfFkAndTransformDoNotAllocate) {
  auto shared = std::make_shared<const RobotModel>(model);
  Eigen::Isometry3d right = Eigen::Isometry3d::Identity();
  right.translation() = V3(0, -0.8, 0);
  const RobotSet set({{"left", shared, Eigen::Isometry3d::Identity()}, {"right", shared, right}});
  RobotSetData data(set);
  const RobotSurfacePoints gripper = RobotSurfacePoints::sample_gripper(model, {});
  const RobotSurfacePoints cloud = RobotSurfacePoints::sample_robot_cloud(model, {});
  test::Cloud g_out(2 * gripper.size()), c_out(2 * cloud.size());
  std::vector<double> q(16, 0.0);
  for (int i = 0; i < 8; ++i) q[i] = q[8 + i] = test::kPandaReady[i];
  test::AllocCounter counter;
  for (int step = 0; step < 100; ++step) {
    q[0] = 0.01 * step;
    q[9] = -0.01 * step;
    ASSERT_TRUE(forward_kinematics(set, q, data).ok());
    ASSERT_TRUE(gripper.to_world(data, g_out.span()).ok());
    ASSERT_TRUE(cloud.to_world(data, c_out.span()).ok());
  }
  EXPECT_EQ(counter.allocations(), 0u);
  // The second arm's points are the first arm's moved by its base (same q on both here).
  std::vector<double> same(16);
  for (int i = 0; i < 8; ++i) same[i] = same[8 + i] = test::kPandaReady[i];
  forward_kinematics(set, same, data);
  gripper.to_world(data, g_out.span());
  for (std::int64_t i = 0; i < gripper.size(); ++i) {
    EXPECT_NEAR(g_out.y[gripper.size() + i], g_out.y[i] - 0.8f, 1e-5);
    EXPECT_EQ(g_out.x[gripper.size() + i], g_out.x[i]);
  }
}

TEST_F(PandaSurface, MissingGripperLinkAndBadConfigsAreInitErrors) {
  GripperSamplingConfig bad;
  bad.links = {{"panda_leftfinger", 0.5}, {"panda_thumb", 0.5}};
  const std::string msg = error_of([&] { RobotSurfacePoints::sample_gripper(model, bad); });
  EXPECT_NE(msg.find("no link named 'panda_thumb'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(test::panda_urdf_path()), std::string::npos) << msg;

  GripperSamplingConfig sum;
  sum.links = {{"panda_hand", 0.5}};
  EXPECT_NE(error_of([&] { sum.validate(); }).find("sum to 0.5"), std::string::npos);
  GripperSamplingConfig twice;
  twice.links = {{"panda_hand", 0.5}, {"panda_hand", 0.5}};
  EXPECT_NE(error_of([&] { twice.validate(); }).find("'panda_hand' listed twice"),
            std::string::npos);
  GripperSamplingConfig negative;
  negative.links = {{"panda_hand", 1.5}, {"panda_leftfinger", -0.5}};
  EXPECT_NE(error_of([&] { negative.validate(); }).find("fraction must be finite and > 0"),
            std::string::npos);
  GripperSamplingConfig none;
  none.num_points = 0;
  EXPECT_NE(error_of([&] { none.validate(); }).find("num_points"), std::string::npos);
  RobotCloudConfig cloud;
  cloud.points_per_m2 = NAN;
  EXPECT_NE(error_of([&] { cloud.validate(); }).find("points_per_m2"), std::string::npos);
  cloud.total_points = -1;
  EXPECT_NE(error_of([&] { cloud.validate(); }).find("total_points"), std::string::npos);

  // A link that exists but has no geometry (the flange frame).
  GripperSamplingConfig frame;
  frame.links = {{"panda_link8", 1.0}};
  EXPECT_NE(error_of([&] {
              RobotSurfacePoints::sample_gripper(model, frame);
            }).find("gripper link 'panda_link8' has no visual geometry"),
            std::string::npos);
}

}  // namespace
}  // namespace gendp
