#include "core/robot_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/robot_test_assets.h"

namespace gendp {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

// Craig's modified DH link transform, written out: RotX(alpha) TransX(a) RotZ(theta) TransZ(d).
Eigen::Matrix4d mdh(double a, double d, double alpha, double theta) {
  const double ca = std::cos(alpha), sa = std::sin(alpha), ct = std::cos(theta),
               st = std::sin(theta);
  Eigen::Matrix4d t;
  t << ct, -st, 0, a,                  //
      st * ca, ct * ca, -sa, -d * sa,  //
      st * sa, ct * sa, ca, d * ca,    //
      0, 0, 0, 1;
  return t;
}

// Franka's published DH table; returns the frames of links 1..7, the flange and the TCP.
std::vector<Eigen::Matrix4d> panda_dh_frames(const std::vector<double>& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  std::vector<Eigen::Matrix4d> frames;
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) {
    t = t * mdh(a[i], d[i], alpha[i], q[i]);
    frames.push_back(t);
  }
  t = t * mdh(0, 0.107, 0, 0);  // flange
  frames.push_back(t);
  t = t * mdh(0, 0, 0, -kPi / 4);              // hand
  frames.push_back(t * mdh(0, 0.1034, 0, 0));  // TCP
  return frames;
}

// Largest |a - b| entry.
double max_abs_diff(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  double m = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m = std::max(m, std::abs(a(i, j) - b(i, j)));
  }
  return m;
}

std::vector<double> random_q(const RobotModel& m, std::mt19937& rng) {
  std::vector<double> q(m.num_positions());
  for (int i = 0; i < m.num_positions(); ++i) {
    std::uniform_real_distribution<double> u(m.limits(i).lower, m.limits(i).upper);
    q[i] = u(rng);
  }
  return q;
}

class PandaModel : public ::testing::Test {
 protected:
  RobotModel model = RobotModel::from_urdf_file(test::panda_urdf_path());
};

TEST_F(PandaModel, PositionsLinksAndPublishedLimits) {
  ASSERT_EQ(model.num_positions(), 8);
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(model.position_name(i), "panda_joint" + std::to_string(i + 1));
  EXPECT_EQ(model.position_name(7), "panda_finger_joint1");
  EXPECT_EQ(model.find_position("panda_finger_joint2"), -1);  // mimic: not a position
  EXPECT_EQ(model.num_links(), 13);
  EXPECT_EQ(model.link_name(0), "panda_link0");
  for (const char* l :
       {"panda_link8", "panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_tcp"}) {
    EXPECT_GE(model.find_link(l), 0) << l;
  }
  const double lower[8] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973, 0.0};
  const double upper[8] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973, 0.04};
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(model.limits(i).lower, lower[i]) << i;
    EXPECT_DOUBLE_EQ(model.limits(i).upper, upper[i]) << i;
  }
  EXPECT_DOUBLE_EQ(model.limits(0).velocity, 2.175);
  EXPECT_DOUBLE_EQ(model.limits(6).effort, 12.0);
  const std::vector<int> chain = model.chain_positions(model.find_link("panda_tcp"));
  EXPECT_EQ(chain, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  ASSERT_EQ(model.link_visuals(model.find_link("panda_hand")).size(), 1u);
  EXPECT_NE(model.link_visuals(model.find_link("panda_hand"))[0].mesh_path.find("meshes/hand.stl"),
            std::string::npos);
}

TEST_F(PandaModel, ForwardKinematicsMatchesTheDhProduct) {
  std::mt19937 rng(1);
  RobotData data(model);
  std::vector<std::vector<double>> configs = {std::vector<double>(8, 0.0),
                                              {test::kPandaReady.begin(), test::kPandaReady.end()}};
  for (int i = 0; i < 20; ++i) configs.push_back(random_q(model, rng));
  const int tcp = model.find_link("panda_tcp");
  for (const auto& q : configs) {
    ASSERT_TRUE(forward_kinematics(model, Eigen::Isometry3d::Identity(), q, data).ok());
    const std::vector<Eigen::Matrix4d> dh = panda_dh_frames(q);
    for (int i = 0; i < 7; ++i) {
      const int link = model.find_link("panda_link" + std::to_string(i + 1));
      EXPECT_LT(max_abs_diff(data.link_world[link].matrix(), dh[i]), 1e-12) << i;
    }
    EXPECT_LT(max_abs_diff(data.link_world[model.find_link("panda_link8")].matrix(), dh[7]), 1e-12);
    EXPECT_LT(max_abs_diff(data.link_world[tcp].matrix(), dh[8]), 1e-12);
  }
  // q = 0: the arm stands straight, flange down at x = a7; TCP 0.1034 below the flange.
  forward_kinematics(model, Eigen::Isometry3d::Identity(), configs[0], data);
  const Eigen::Vector3d p = data.link_world[tcp].translation();
  EXPECT_NEAR(p.x(), 0.088, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.333 + 0.316 + 0.384 - 0.107 - 0.1034, 1e-12);
}

TEST_F(PandaModel, FingersSlideAlongTheHandAndTheSecondMimicsTheFirst) {
  RobotData data(model);
  std::vector<double> q(test::kPandaReady.begin(), test::kPandaReady.end());
  const int hand = model.find_link("panda_hand");
  const int left = model.find_link("panda_leftfinger");
  const int right = model.find_link("panda_rightfinger");
  for (double w : {0.0, 0.013, 0.04}) {
    q[7] = w;
    forward_kinematics(model, Eigen::Isometry3d::Identity(), q, data);
    const Eigen::Isometry3d in_hand_l = data.link_world[hand].inverse() * data.link_world[left];
    const Eigen::Isometry3d in_hand_r = data.link_world[hand].inverse() * data.link_world[right];
    EXPECT_LT((in_hand_l.translation() - Eigen::Vector3d(0, w, 0.0584)).norm(), 1e-12);
    EXPECT_LT((in_hand_r.translation() - Eigen::Vector3d(0, -w, 0.0584)).norm(), 1e-12);
    EXPECT_LT((in_hand_l.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST_F(PandaModel, BasePoseMovesEveryLink) {
  std::mt19937 rng(2);
  const std::vector<double> q = random_q(model, rng);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  base.translation() = Eigen::Vector3d(0.5, -0.2, 0.1);
  RobotData at_origin(model), moved(model);
  forward_kinematics(model, Eigen::Isometry3d::Identity(), q, at_origin);
  forward_kinematics(model, base, q, moved);
  for (int l = 0; l < model.num_links(); ++l) {
    EXPECT_LT(max_abs_diff((base * at_origin.link_world[l]).matrix(), moved.link_world[l].matrix()),
              1e-12);
  }
}

// Log map of a rotation matrix as a rotation vector.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TEST_F(PandaModel, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  RobotData data(model), plus(model), minus(model);
  const int tcp = model.find_link("panda_tcp");
  const int left = model.find_link("panda_leftfinger");
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, model.num_positions());
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<double> q = random_q(model, rng);
    forward_kinematics(model, Eigen::Isometry3d::Identity(), q, data);
    for (int link : {tcp, left}) {
      const Eigen::Vector3d p = data.link_world[link].translation();
      ASSERT_TRUE(frame_jacobian(model, data, link, p, jac).ok());
      for (int i = 0; i < model.num_positions(); ++i) {
        std::vector<double> qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        forward_kinematics(model, Eigen::Isometry3d::Identity(), qp, plus);
        forward_kinematics(model, Eigen::Isometry3d::Identity(), qm, minus);
        const Eigen::Vector3d dv =
            (plus.link_world[link].translation() - minus.link_world[link].translation()) / (2 * h);
        const Eigen::Vector3d dw = rotation_vector(plus.link_world[link].linear() *
                                                   minus.link_world[link].linear().transpose()) /
                                   (2 * h);
        EXPECT_LT((jac.col(i).head<3>() - dv).norm(), 1e-7) << "link " << link << " q" << i;
        EXPECT_LT((jac.col(i).tail<3>() - dw).norm(), 1e-7) << "link " << link << " q" << i;
      }
    }
    // The finger position moves the left finger only; the TCP does not depend on it.
    frame_jacobian(model, data, tcp, data.link_world[tcp].translation(), jac);
    EXPECT_EQ(jac.col(7).norm(), 0.0);
  }
}

TEST_F(PandaModel, TwoArmSetUsesEachArmsSliceAndBase) {
  auto shared = std::make_shared<const RobotModel>(model);
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity(), right = Eigen::Isometry3d::Identity();
  left.translation() = Eigen::Vector3d(0, 0.4, 0);
  right.translation() = Eigen::Vector3d(0, -0.4, 0);
  right.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const RobotSet set({{"left", shared, left}, {"right", shared, right}});
  ASSERT_EQ(set.num_positions(), 16);
  EXPECT_EQ(set.position_offset(1), 8);
  std::mt19937 rng(4);
  std::vector<double> q = random_q(model, rng);
  const std::vector<double> q2 = random_q(model, rng);
  q.insert(q.end(), q2.begin(), q2.end());
  RobotSetData data(set);
  ASSERT_TRUE(forward_kinematics(set, q, data).ok());
  RobotData single(model);
  const int tcp = model.find_link("panda_tcp");
  forward_kinematics(model, right, q2, single);
  EXPECT_LT(max_abs_diff(data.arms[1].link_world[tcp].matrix(), single.link_world[tcp].matrix()),
            1e-15);
  EXPECT_EQ(forward_kinematics(set, std::vector<double>(15, 0.0), data).code, StepCode::kBadInput);
  EXPECT_NE(error_of([&] {
              RobotSet({{"a", shared, left}, {"a", shared, right}});
            }).find("two arms named 'a'"),
            std::string::npos);
  EXPECT_NE(error_of([] { RobotSet({}); }).find("no arms"), std::string::npos);
}

TEST_F(PandaModel, ForwardKinematicsAndJacobianDoNotAllocate) {
  RobotData data(model);
  Eigen::Matrix<double, 6, 8> jac;
  std::vector<double> q(test::kPandaReady.begin(), test::kPandaReady.end());
  const int tcp = model.find_link("panda_tcp");
  test::AllocCounter counter;
  for (int i = 0; i < 100; ++i) {
    q[0] = 0.01 * i;
    forward_kinematics(model, Eigen::Isometry3d::Identity(), q, data);
    frame_jacobian(model, data, tcp, data.link_world[tcp].translation(), jac);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST_F(PandaModel, BadStepInputsAreStatusesNotThrows) {
  RobotData data(model);
  std::vector<double> q(8, 0.0);
  EXPECT_EQ(
      forward_kinematics(model, Eigen::Isometry3d::Identity(), std::vector<double>(7, 0.0), data)
          .code,
      StepCode::kBadInput);
  q[3] = NAN;
  EXPECT_EQ(forward_kinematics(model, Eigen::Isometry3d::Identity(), q, data).code,
            StepCode::kNonFiniteInput);
  Eigen::Matrix<double, 6, 7> wrong;
  EXPECT_EQ(frame_jacobian(model, data, 1, Eigen::Vector3d::Zero(), wrong).code,
            StepCode::kBadInput);
}

std::string urdf_with(const std::string& body) {
  return "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"base\"/>" + body + "</robot>";
}

TEST(RobotModelErrors, BadUrdfsNameTheFileAndTheProblem) {
  EXPECT_NE(error_of([] {
              RobotModel::from_urdf_file("/nonexistent/robot.urdf");
            }).find("robot '/nonexistent/robot.urdf': cannot open"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              RobotModel::from_urdf_string("<robot name=", "broken.urdf", ".");
            }).find("robot 'broken.urdf': malformed URDF"),
            std::string::npos);
  const std::string floating = urdf_with(
      "<link name=\"a\"/><joint name=\"free\" type=\"floating\"><parent link=\"base\"/>"
      "<child link=\"a\"/></joint>");
  EXPECT_NE(error_of([&] {
              RobotModel::from_urdf_string(floating, "f.urdf", ".");
            }).find("joint 'free' has an unsupported type"),
            std::string::npos);
  const std::string mimic = urdf_with(
      "<link name=\"a\"/><joint name=\"j\" type=\"prismatic\"><parent link=\"base\"/>"
      "<child link=\"a\"/><axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" "
      "velocity=\"1\"/><mimic joint=\"ghost\"/></joint>");
  EXPECT_NE(error_of([&] {
              RobotModel::from_urdf_string(mimic, "m.urdf", ".");
            }).find("joint 'j' mimics 'ghost'"),
            std::string::npos);
  const std::string package = urdf_with(
      "<link name=\"a\"><visual><geometry><mesh filename=\"package://x/a.stl\"/></geometry>"
      "</visual></link><joint name=\"j\" type=\"fixed\"><parent link=\"base\"/>"
      "<child link=\"a\"/></joint>");
  EXPECT_NE(error_of([&] {
              RobotModel::from_urdf_string(package, "p.urdf", ".");
            }).find("package:// URIs are not supported"),
            std::string::npos);
  const RobotModel ok = RobotModel::from_urdf_file(test::panda_urdf_path());
  EXPECT_NE(error_of([&] {
              ok.require_link("panda_thumb", "a test link");
            }).find("no link named 'panda_thumb' (a test link)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { ok.require_link("x", "y"); }).find(test::panda_urdf_path()),
            std::string::npos);
}

TEST(RobotModelErrors, MissingMeshNamesTheLinkAndFile) {
  const std::string urdf = urdf_with(
      "<link name=\"a\"><visual><geometry><mesh filename=\"missing.stl\"/></geometry>"
      "</visual></link><joint name=\"j\" type=\"fixed\"><parent link=\"base\"/>"
      "<child link=\"a\"/></joint>");
  const RobotModel m = RobotModel::from_urdf_string(urdf, "mesh.urdf", "/tmp/nowhere");
  const std::string msg = error_of([&] { load_link_mesh(m, m.find_link("a")); });
  EXPECT_NE(msg.find("link 'a'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/tmp/nowhere/missing.stl"), std::string::npos) << msg;
}

TEST(RobotModelPrimitives, TessellatedVisualsHaveTheExpectedAreaAndPlacement) {
  const std::string urdf = urdf_with(
      "<link name=\"a\"><visual><origin xyz=\"1 2 3\"/><geometry><box size=\"0.1 0.2 0.3\"/>"
      "</geometry></visual></link><joint name=\"j\" type=\"fixed\"><parent link=\"base\"/>"
      "<child link=\"a\"/></joint>"
      "<link name=\"c\"><visual><geometry><cylinder radius=\"0.05\" length=\"0.4\"/></geometry>"
      "</visual><visual><geometry><sphere radius=\"0.1\"/></geometry></visual></link>"
      "<joint name=\"k\" type=\"fixed\"><parent link=\"base\"/><child link=\"c\"/></joint>");
  const RobotModel m = RobotModel::from_urdf_string(urdf, "prim.urdf", ".");
  const TriangleMesh box = load_link_mesh(m, m.find_link("a"));
  EXPECT_NEAR(box.surface_area(), 2 * (0.1 * 0.2 + 0.2 * 0.3 + 0.1 * 0.3), 1e-6);
  double cx = 0;
  for (const auto& v : box.vertices) cx += v[0];
  EXPECT_NEAR(cx / box.vertices.size(), 1.0, 1e-6);
  const TriangleMesh c = load_link_mesh(m, m.find_link("c"));
  const int n = kPrimitiveSegments;
  const double polygon = 0.5 * n * 0.05 * 0.05 * std::sin(2 * kPi / n);
  const double side = n * 2 * 0.05 * std::sin(kPi / n) * 0.4;
  // Cylinder exactly (polygon prism); the UV sphere within 2 % of 4 pi r^2.
  const double sphere = c.surface_area() - (2 * polygon + side);
  EXPECT_NEAR(sphere, 4 * kPi * 0.01, 0.02 * 4 * kPi * 0.01);
}

}  // namespace
}  // namespace gendp
