// Forward kinematics and the TCP Jacobian against an independent chain computation (orocos KDL
// built straight from urdfdom's model, not from our loader), and against finite differences.
#include "roboplace/core/kinematics.h"

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "roboplace/core/urdf_loader.h"
#include "test_support.h"

namespace roboplace {
namespace {

namespace fs = std::filesystem;
using testing::DataPath;
using testing::RandomJoints;
using testing::VendorUrdfDir;

KDL::Frame ToKdl(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

KDL::Frame ToKdl(const Isometry3& X) {
  KDL::Rotation R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = X.linear()(r, c);
  return KDL::Frame(R, KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z()));
}

// The largest difference of a coefficient of the rotation or the translation.
double LargestDifference(const KDL::Frame& X_kdl, const Isometry3& X) {
  double worst = 0.0;
  for (int r = 0; r < 3; ++r) {
    worst = std::max(worst, std::abs(X_kdl.p(r) - X.translation()(r)));
    for (int col = 0; col < 3; ++col) {
      worst = std::max(worst, std::abs(X_kdl.M(r, col) - X.linear()(r, col)));
    }
  }
  return worst;
}

// The chain from the root link to `tip`, one KDL segment per URDF joint, as kdl_parser builds it.
KDL::Chain ChainFromUrdf(const std::string& path, const std::string& tip, const Isometry3& X_FT) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throw std::runtime_error("urdfdom cannot parse " + path);
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr link = model->getLink(tip); link && link->parent_joint;
       link = link->getParent()) {
    joints.push_back(link->parent_joint);
  }
  std::reverse(joints.begin(), joints.end());
  KDL::Chain chain;
  for (const auto& joint : joints) {
    const KDL::Frame F_PJ = ToKdl(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) {
      chain.addSegment(
          KDL::Segment(joint->child_link_name, KDL::Joint(joint->name, KDL::Joint::None), F_PJ));
    } else {
      const KDL::Vector axis(joint->axis.x, joint->axis.y, joint->axis.z);
      chain.addSegment(
          KDL::Segment(joint->child_link_name,
                       KDL::Joint(joint->name, F_PJ.p, F_PJ.M * axis, KDL::Joint::RotAxis), F_PJ));
    }
  }
  chain.addSegment(KDL::Segment("tcp", KDL::Joint(KDL::Joint::None), ToKdl(X_FT)));
  return chain;
}

struct RobotCase {
  std::string path;
  std::vector<std::string> package_paths;
  bool kinematics_only = false;
  std::string tool;
};

std::vector<RobotCase> AllRobots() {
  std::vector<RobotCase> cases;
  for (const auto& entry : fs::directory_iterator(DataPath("robots"))) {
    if (entry.path().extension() == ".urdf")
      cases.push_back({entry.path().string(), {}, false, ""});
  }
  cases.push_back(
      {DataPath("robots/kuka_kr6r900sixx.urdf"), {}, false, DataPath("tools/drill.yaml")});
  const std::string vendor = VendorUrdfDir();
  if (!vendor.empty()) {
    cases.push_back({vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf", {vendor}, false, ""});
    cases.push_back({vendor + "/kuka_kr6_support/urdf/kr6r700sixx.urdf", {vendor}, false, ""});
    cases.push_back({vendor + "/ur_description/urdf/ur5.urdf", {vendor}, false, ""});
    cases.push_back({vendor + "/ur_description/urdf/ur5e.urdf", {vendor}, false, ""});
    for (const auto& entry : fs::directory_iterator(vendor + "/no_meshes")) {
      cases.push_back({entry.path().string(), {vendor}, true, ""});
    }
  }
  std::sort(cases.begin(), cases.end(), [](const RobotCase& a, const RobotCase& b) {
    return a.path + a.tool < b.path + b.tool;
  });
  return cases;
}

Robot Load(const RobotCase& c) {
  RobotLoadOptions options;
  options.package_paths = c.package_paths;
  options.kinematics_only = c.kinematics_only;
  options.tool_file = c.tool;
  return LoadRobotFromUrdf(c.path, options);
}

TEST(ForwardKinematics, MatchesKdlOnTenThousandRandomConfigurationsOfEveryRobot) {
  for (const RobotCase& c : AllRobots()) {
    SCOPED_TRACE(c.path + " " + c.tool);
    const Robot robot = Load(c);
    KDL::Chain chain = ChainFromUrdf(c.path, robot.tip_link(), robot.tool().X_FT);
    ASSERT_EQ(chain.getNrOfJoints(), 6u);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    // Segment index (1-based count) that ends with each movable joint's child link.
    std::vector<int> joint_segment;
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      if (chain.getSegment(s).getJoint().getType() != KDL::Joint::None)
        joint_segment.push_back(s + 1);
    }
    std::mt19937 rng(42);
    KinematicState state;
    KDL::JntArray q_kdl(6);
    KDL::Jacobian J_kdl(6);
    double worst_pose = 0, worst_jacobian = 0, worst_origin = 0;
    for (int i = 0; i < 10000; ++i) {
      const JointVector q = RandomJoints(robot, rng);
      for (int k = 0; k < 6; ++k) q_kdl(k) = q[k];
      ForwardKinematics(robot, q, &state);
      const Jacobian J = TcpJacobian(state);
      KDL::Frame X;
      ASSERT_GE(fk.JntToCart(q_kdl, X), 0);
      ASSERT_GE(jac.JntToJac(q_kdl, J_kdl), 0);
      worst_pose = std::max(worst_pose, LargestDifference(X, state.X_BT));
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col < 6; ++col)
          worst_jacobian = std::max(worst_jacobian, std::abs(J_kdl(r, col) - J(r, col)));
      for (int k = 0; k < 6; ++k) {
        KDL::Frame X_joint;
        ASSERT_GE(fk.JntToCart(q_kdl, X_joint, joint_segment[k]), 0);
        for (int r = 0; r < 3; ++r)
          worst_origin = std::max(worst_origin, std::abs(X_joint.p(r) - state.p_BJ[k](r)));
      }
    }
    EXPECT_LT(worst_pose, 1e-12);
    EXPECT_LT(worst_jacobian, 1e-12);
    EXPECT_LT(worst_origin, 1e-12);
  }
}

// Joint axes off the coordinate axes (forward kinematics turns about coordinate axes in a short
// path and about any other axis in full) and joint frames turned from their parents.
TEST(ForwardKinematics, MatchesKdlWithObliqueJointAxes) {
  const char* axes[6] = {"0 0 1", "0.6 0 0.8", "0 -1 0", "0.48 0.6 0.64", "-1 0 0", "0 0.8 -0.6"};
  const char* rpy[6] = {"0 0 0", "0.3 0 0", "0 0 0", "0 0.5 -0.2", "0 0 0", "1.2 0.1 0"};
  std::string urdf = "<robot name=\"oblique\"><link name=\"base\"/>";
  for (int k = 0; k < 6; ++k) {
    urdf += "<link name=\"l" + std::to_string(k + 1) + "\"/>";
    urdf += "<joint name=\"j" + std::to_string(k + 1) + "\" type=\"revolute\"><parent link=\"" +
            (k == 0 ? std::string("base") : "l" + std::to_string(k)) + "\"/><child link=\"l" +
            std::to_string(k + 1) + "\"/><origin xyz=\"0.05 0.02 0.2\" rpy=\"" + rpy[k] +
            "\"/><axis xyz=\"" + axes[k] +
            "\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>";
  }
  urdf += "</robot>";
  const fs::path path = fs::temp_directory_path() / "roboplace_oblique_axes.urdf";
  {
    std::ofstream out(path);
    out << urdf;
  }
  RobotLoadOptions options;
  options.kinematics_only = true;
  const Robot robot = LoadRobotFromUrdf(path.string(), options);
  KDL::Chain chain = ChainFromUrdf(path.string(), robot.tip_link(), robot.tool().X_FT);
  fs::remove(path);
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::mt19937 rng(7);
  KinematicState state;
  KDL::JntArray q_kdl(6);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const JointVector q = RandomJoints(robot, rng);
    for (int k = 0; k < 6; ++k) q_kdl(k) = q[k];
    ForwardKinematics(robot, q, &state);
    KDL::Frame X;
    ASSERT_GE(fk.JntToCart(q_kdl, X), 0);
    worst = std::max(worst, LargestDifference(X, state.X_BT));
  }
  EXPECT_LT(worst, 1e-12);
}

Vector3 RotationError(const Matrix3& R_a, const Matrix3& R_b) {
  const Eigen::AngleAxisd aa(R_a * R_b.transpose());
  return aa.axis() * aa.angle();
}

TEST(TcpJacobian, MatchesCentralFiniteDifferences) {
  std::mt19937 rng(7);
  for (const RobotCase& c : AllRobots()) {
    SCOPED_TRACE(c.path);
    const Robot robot = Load(c);
    KinematicState state;
    for (int i = 0; i < 200; ++i) {
      const JointVector q = RandomJoints(robot, rng);
      ForwardKinematics(robot, q, &state);
      const Jacobian J = TcpJacobian(state);
      const double h = 1e-6;
      for (int k = 0; k < 6; ++k) {
        JointVector qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        const Isometry3 Xp = TcpPose(robot, qp), Xm = TcpPose(robot, qm);
        const Vector3 v = (Xp.translation() - Xm.translation()) / (2 * h);
        const Vector3 w = RotationError(Xp.linear(), Xm.linear()) / (2 * h);
        EXPECT_LT((v - J.block<3, 1>(0, k)).norm(), 1e-7) << "joint " << k + 1;
        EXPECT_LT((w - J.block<3, 1>(3, k)).norm(), 1e-7) << "joint " << k + 1;
      }
    }
  }
}

TEST(ForwardKinematics, ReadsTheKr6ZeroPoseFromThePublishedParameters) {
  // KR6 R900 sixx at q = 0 (KUKA's zero: upper arm and forearm horizontal, pointing forward):
  // tool0 at x = a1 + c2 + c3 + c4 = 0.025 + 0.455 + 0.420 + 0.080, z = c1 - a2 = 0.400 + 0.035,
  // with its z axis (tool0 is the flange turned +90 deg about y) pointing forward along x.
  const Robot robot = LoadRobotFromUrdf(DataPath("robots/kuka_kr6r900sixx.urdf"));
  const Isometry3 X_BT = TcpPose(robot, JointVector::Zero());
  EXPECT_NEAR(X_BT.translation().x(), 0.980, 1e-12);
  EXPECT_NEAR(X_BT.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(X_BT.translation().z(), 0.435, 1e-12);
  EXPECT_NEAR(X_BT.linear().col(2).x(), 1.0, 1e-12);
}

TEST(LinkPoses, PlacesEveryLinkOnItsChainFrame) {
  const Robot robot = LoadRobotFromUrdf(DataPath("robots/ur5.urdf"));
  KinematicState state;
  std::mt19937 rng(3);
  ForwardKinematics(robot, RandomJoints(robot, rng), &state);
  std::vector<Isometry3> X_BL;
  LinkPoses(robot, state, &X_BL);
  ASSERT_EQ(X_BL.size(), robot.links().size());
  for (size_t i = 0; i < X_BL.size(); ++i) {
    const ChainLink& link = robot.links()[i];
    EXPECT_TRUE(X_BL[i].isApprox(state.X_BL[link.frame] * link.X_AL, 1e-12)) << link.name;
  }
}

}  // namespace
}  // namespace roboplace
