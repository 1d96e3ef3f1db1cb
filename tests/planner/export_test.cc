// Tests of the export (export.h): the cell URDF read back by urdfdom and its kinematics composed
// here from the joint origins and axes and by orocos KDL (not core's kinematics), at the plan's
// joint angles, against the plan's poses; its names; check_urdf when installed; and the joint paths
// against the execution check.
#include "roboplace/planner/export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <map>
#include <set>
#include <string>

#include "roboplace/core/kinematics.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/verify.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The default scene planned once per test binary (robustness off: the joint paths are the
// nominal check's).
const Scene& DefaultScene() {
  static const Scene scene = [] {
    Scene loaded = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
    loaded.verification.robustness_samples = 0;
    return loaded;
  }();
  return scene;
}

const PlanResult& DefaultPlan() {
  static const PlanResult plan = Plan(DefaultScene());
  return plan;
}

Isometry3 FromUrdf(const urdf::Pose& pose) {
  Isometry3 X = Isometry3::Identity();
  X.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .toRotationMatrix();
  return X;
}

// Pose in the root link ("world") of `link`, each joint's origin composed with its motion at the
// angle `q` gives its name (0 when absent), from the link up to the root.
Isometry3 LinkPose(const urdf::ModelInterface& model, const std::string& link,
                   const std::map<std::string, double>& q) {
  Isometry3 X_WL = Isometry3::Identity();
  urdf::LinkConstSharedPtr current = model.getLink(link);
  EXPECT_TRUE(current) << link;
  while (current && current->parent_joint) {
    const urdf::Joint& joint = *current->parent_joint;
    const auto it = q.find(joint.name);
    const double angle = it == q.end() ? 0.0 : it->second;
    const Vector3 axis(joint.axis.x, joint.axis.y, joint.axis.z);
    Isometry3 motion = Isometry3::Identity();
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      motion.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    } else if (joint.type == urdf::Joint::PRISMATIC) {
      motion.translation() = angle * axis;
    }
    X_WL = FromUrdf(joint.parent_to_joint_origin_transform) * motion * X_WL;
    current = model.getLink(joint.parent_link_name);
  }
  return X_WL;
}

// The same pose by orocos KDL: the chain from the root to `link`, one segment per URDF joint as
// kdl_parser builds it, solved by KDL's recursive FK.
Isometry3 KdlLinkPose(const urdf::ModelInterface& model, const std::string& link,
                      const std::map<std::string, double>& q) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l && l->parent_joint; l = l->getParent()) {
    joints.push_back(l->parent_joint);
  }
  std::reverse(joints.begin(), joints.end());
  KDL::Chain chain;
  std::vector<double> angles;
  for (const urdf::JointConstSharedPtr& joint : joints) {
    const urdf::Pose& pose = joint->parent_to_joint_origin_transform;
    double x, y, z, w;
    pose.rotation.getQuaternion(x, y, z, w);
    const KDL::Frame F_PJ(KDL::Rotation::Quaternion(x, y, z, w),
                          KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
    if (joint->type == urdf::Joint::FIXED) {
      chain.addSegment(KDL::Segment(joint->child_link_name, KDL::Joint(KDL::Joint::None), F_PJ));
      continue;
    }
    const KDL::Vector axis(joint->axis.x, joint->axis.y, joint->axis.z);
    chain.addSegment(
        KDL::Segment(joint->child_link_name,
                     KDL::Joint(joint->name, F_PJ.p, F_PJ.M * axis, KDL::Joint::RotAxis), F_PJ));
    const auto it = q.find(joint->name);
    angles.push_back(it == q.end() ? 0.0 : it->second);
  }
  KDL::JntArray q_kdl(static_cast<unsigned>(angles.size()));
  for (std::size_t k = 0; k < angles.size(); ++k) q_kdl(static_cast<unsigned>(k)) = angles[k];
  KDL::Frame F_WL;
  KDL::ChainFkSolverPos_recursive(chain).JntToCart(q_kdl, F_WL);
  Isometry3 X_WL = Isometry3::Identity();
  for (int r = 0; r < 3; ++r) {
    X_WL.translation()(r) = F_WL.p(r);
    for (int c = 0; c < 3; ++c) X_WL.linear()(r, c) = F_WL.M(r, c);
  }
  return X_WL;
}

double MaxDifference(const Isometry3& a, const Isometry3& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// Every pose of the plan: the cell URDF's TCP frame at the plan's q is the plan's TCP pose (core
// FK at the base, to 1e-12) and the pose the trajectory asks for (the IK's tolerance, 1e-6).
void ExpectCellGivesThePlansPoses(const Scene& scene, const PlanResult& plan, bool asked_poses) {
  const std::string text = CellUrdf(scene, plan);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  ASSERT_TRUE(model) << "urdfdom rejects the cell URDF";
  EXPECT_EQ(model->getRoot()->name, "world");
  int checked = 0;
  for (const TrajectoryRecord& record : plan.trajectories) {
    const int i = scene.FindTrajectory(record.name);
    ASSERT_GE(i, 0) << record.name;
    const Vector3 p_WE = scene.X_WP * scene.trajectories[i].p_PE;
    const Vector3 p_WG = scene.X_WP * scene.trajectories[i].p_PG;
    for (const PoseRecord& pose : record.poses) {
      if (!pose.reachable) continue;
      const Robot& robot = *scene.robots[pose.robot].robot;
      std::map<std::string, double> q;
      for (int k = 0; k < kNumJoints; ++k) {
        q[CellName(scene, pose.robot, robot.joint(k).name)] = pose.q[k];
      }
      const Isometry3 X_WT = LinkPose(*model, CellTcpLink(scene, pose.robot), q);
      const Isometry3 X_WB = BasePose(scene, plan.placement, pose.robot);
      EXPECT_LT(MaxDifference(X_WT, X_WB * TcpPose(robot, pose.q)), 1e-12)
          << record.name << " robot " << pose.robot << " s " << pose.s;
      const Isometry3 X_WT_kdl = KdlLinkPose(*model, CellTcpLink(scene, pose.robot), q);
      EXPECT_LT(MaxDifference(X_WT_kdl, X_WB * TcpPose(robot, pose.q)), 1e-12)
          << "KDL: " << record.name << " robot " << pose.robot << " s " << pose.s;
      if (asked_poses) {
        const Vector3 p_WQ = p_WE + pose.s * (p_WG - p_WE);
        const Isometry3 X_WT_asked = ToolPose(p_WQ, (p_WG - p_WE).normalized(), X_WB.translation(),
                                              plan.placement.RollAt(pose.robot, i));
        EXPECT_LT(MaxDifference(X_WT, X_WT_asked), 1e-6) << record.name << " robot " << pose.robot;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, static_cast<int>(scene.trajectories.size() * scene.robots.size()));
}

TEST(CellUrdf, GivesThePlansPosesAtThePlansJointAnglesOnTheDefaultScene) {
  ASSERT_EQ(DefaultPlan().status, PlanStatus::kFeasible) << DefaultPlan().reason;
  ExpectCellGivesThePlansPoses(DefaultScene(), DefaultPlan(), /*asked_poses=*/true);
}

TEST(CellUrdf, GivesThePlansPosesOnTheVendorMeshSceneWhenPresent) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  const Scene scene =
      LoadScene(roboplace::testing::SourcePath("tests/planner/data/vendor_dual_kr6.yaml"));
  // The default plan's bases, with the poses the vendor robots take there.
  const PlanResult plan = EvaluateScenePlacement(scene, DefaultPlan().placement);
  ExpectCellGivesThePlansPoses(scene, plan, /*asked_poses=*/true);
  const std::string text = CellUrdf(scene, plan);
  EXPECT_THAT(text, HasSubstr("filename=\"package://kuka_kr6_support/meshes/kr6_agilus/"));
  // The vendor's visuals come along as written: colours and limits.
  EXPECT_THAT(text, HasSubstr("<color rgba=\"0.5058823529411764 0.47058823529411764 "));
  EXPECT_THAT(text, HasSubstr("upper=\"0.7853981633974483\" velocity=\"5.235987755982989\""));
}

TEST(CellUrdf, PrefixesEveryRobotNameAndNoNameCollides) {
  const Scene& scene = DefaultScene();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(CellUrdf(scene, DefaultPlan()));
  ASSERT_TRUE(model);
  std::set<std::string> environment;
  for (const EnvironmentObject& object : scene.environment) environment.insert(object.name);
  std::set<std::string> links;
  for (const auto& [name, link] : model->links_) {
    links.insert(name);
    if (name == "world" || environment.count(name)) continue;
    EXPECT_TRUE(name.starts_with("guide_") || name.starts_with("instrument_")) << name;
  }
  for (const EnvironmentObject& object : scene.environment) EXPECT_TRUE(links.count(object.name));
  for (int r = 0; r < 2; ++r) {
    const Robot& robot = *scene.robots[r].robot;
    for (const ChainLink& link : robot.links()) {
      EXPECT_TRUE(links.count(CellName(scene, r, link.name))) << link.name;
    }
    for (const ChainJoint& joint : robot.joints()) {
      const urdf::JointConstSharedPtr cell_joint = model->getJoint(CellName(scene, r, joint.name));
      ASSERT_TRUE(cell_joint) << joint.name;
      EXPECT_EQ(cell_joint->type, urdf::Joint::REVOLUTE);
      ASSERT_TRUE(cell_joint->limits);
      EXPECT_DOUBLE_EQ(cell_joint->limits->lower, joint.limits.lower);
      EXPECT_DOUBLE_EQ(cell_joint->limits->upper, joint.limits.upper);
    }
    EXPECT_TRUE(links.count(CellName(scene, r, "tool")));
    EXPECT_TRUE(links.count(CellTcpLink(scene, r)));
  }
}

TEST(CellUrdf, RefusesTwoNamesThatCollide) {
  Scene scene = DefaultScene();
  scene.environment[0].name = "guide_tool";  // The guide's tool link.
  EXPECT_THAT([&] { CellUrdf(scene, DefaultPlan()); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("link name 'guide_tool' of environment object 'guide_tool' is also the "
                            "name of a link of robot 'guide'")));
}

// Mesh paths: package:// and absolute ones kept as written, a relative one made absolute against
// the robot URDF's folder (the cell URDF is written elsewhere); the materials renamed with the
// robot; transmissions left out.
TEST(CellUrdf, KeepsPackagePathsAndAnchorsRelativeMeshPaths) {
  const std::string dir = roboplace::testing::MakeTempDir();
  std::string urdf =
      roboplace::testing::ReadFile(roboplace::testing::DataPath("robots/kuka_kr6r900sixx.urdf"));
  const std::string base = "<link name=\"base_link\">";
  ASSERT_NE(urdf.find(base), std::string::npos);
  urdf.replace(urdf.find(base), base.size(),
               base +
                   "<visual><geometry><mesh filename=\"meshes/base.dae\"/></geometry>"
                   "<material name=\"orange\"/></visual>"
                   "<visual><geometry><mesh filename=\"package://kuka/base.dae\"/></geometry>"
                   "</visual>");
  const std::string close = "</robot>";
  urdf.replace(urdf.rfind(close), close.size(),
               "<material name=\"orange\"><color rgba=\"1 0.5 0 1\"/></material>"
               "<transmission name=\"t1\"><joint name=\"joint_a1\"/></transmission>" +
                   close);
  std::filesystem::create_directories(dir + "/robot");
  roboplace::testing::WriteFile(dir + "/robot/kr6.urdf", urdf);
  Scene scene = DefaultScene();
  for (SceneRobot& robot : scene.robots) robot.urdf_path = dir + "/robot/kr6.urdf";
  const std::string cell = CellUrdf(scene, DefaultPlan());
  EXPECT_THAT(cell, HasSubstr("filename=\"file://" + dir + "/robot/meshes/base.dae\""));
  EXPECT_THAT(cell, HasSubstr("filename=\"package://kuka/base.dae\""));
  EXPECT_THAT(cell, HasSubstr("<material name=\"guide_orange\">"));
  EXPECT_THAT(cell, HasSubstr("<material name=\"instrument_orange\" />"));
  EXPECT_THAT(cell, Not(HasSubstr("transmission")));
  EXPECT_TRUE(urdf::parseURDF(cell));
}

TEST(CellUrdf, PassesCheckUrdfWhenInstalled) {
  if (std::system("command -v check_urdf > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "check_urdf not installed (liburdfdom-tools)";
  }
  const std::string path = roboplace::testing::MakeTempDir() + "/cell.urdf";
  roboplace::testing::WriteFile(path, CellUrdf(DefaultScene(), DefaultPlan()));
  const std::string log = path + ".log";
  EXPECT_EQ(std::system(("check_urdf '" + path + "' > '" + log + "' 2>&1").c_str()), 0)
      << roboplace::testing::ReadFile(log);
  EXPECT_THAT(roboplace::testing::ReadFile(log), HasSubstr("Successfully Parsed XML"));
}

// The joint paths are the check's samples: as many, and at s = 0 and s = 1 the TCP (core FK) at
// the entry and the target on the trajectory's axis.
TEST(RecordJointPaths, AreTheSamplesTheExecutionCheckChecked) {
  const Scene& scene = DefaultScene();
  const PlanResult& plan = DefaultPlan();
  const VerificationResult verification = VerifyPlan(scene, plan);
  const std::vector<TrajectoryJointPath> paths = RecordJointPaths(scene, plan);
  ASSERT_EQ(paths.size(), scene.trajectories.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const TrajectoryJointPath& path = paths[i];
    const TrajectoryCheck& check = verification.trajectories[i];
    EXPECT_EQ(path.trajectory, check.name);
    EXPECT_EQ(path.ok, check.ok);
    EXPECT_EQ(path.fallback, check.fallback);
    const Vector3 p_WE = scene.X_WP * scene.trajectories[i].p_PE;
    const Vector3 p_WG = scene.X_WP * scene.trajectories[i].p_PG;
    const Vector3 d_W = (p_WG - p_WE).normalized();
    ASSERT_EQ(path.robots.size(), 2u);
    for (int r = 0; r < 2; ++r) {
      const RobotJointPath& robot_path = path.robots[r];
      const Robot& robot = *scene.robots[r].robot;
      ASSERT_EQ(static_cast<int>(robot_path.samples.size()), check.samples) << check.name;
      EXPECT_EQ(robot_path.joint_names[0], CellName(scene, r, robot.joint(0).name));
      EXPECT_EQ(robot_path.samples.front().s, 0.0);
      const bool guide = scene.robots[r].role == RobotRole::kGuide;
      const Isometry3 X_WB = BasePose(scene, plan.placement, r);
      for (const JointSample* sample : {&robot_path.samples.front(), &robot_path.samples.back()}) {
        const Isometry3 X_WT = X_WB * TcpPose(robot, sample->q);
        const Vector3 p_WQ = guide ? p_WE : Vector3(p_WE + sample->s * (p_WG - p_WE));
        EXPECT_LT((X_WT.translation() - p_WQ).norm(), 1e-6) << check.name << " " << r;
        EXPECT_LT((X_WT.linear().col(2) - d_W).norm(), 1e-6) << check.name << " " << r;
      }
      if (check.ok && !guide) {
        EXPECT_EQ(robot_path.samples.back().s, 1.0) << check.name;
      }
      if (guide) {
        EXPECT_EQ(robot_path.samples.front().q, robot_path.samples.back().q);
      }
    }
    // The CSV holds the same samples: a header and one row each.
    const std::string csv = JointPathCsv(path, 1);
    EXPECT_THAT(csv, StartsWith("s," + path.robots[1].joint_names[0] + ","));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), check.samples + 1);
    const nlohmann::json json = JointPathToJson(path);
    EXPECT_EQ(json.at("robots")[1].at("samples").size(), static_cast<std::size_t>(check.samples));
    EXPECT_EQ(json.at("robots")[1].at("samples").back().at("q")[5].get<double>(),
              path.robots[1].samples.back().q[5]);
  }
}

// Where the plan's own branch fails a trajectory and the check falls back to another, the joint
// path follows the fallback (the configurations the check passed), not the failed attempt.
TEST(RecordJointPaths, FollowsTheFallbackTheCheckTook) {
  const Scene& scene = DefaultScene();
  PlanResult plan = DefaultPlan();
  // The instrument's wrist flipped on the first trajectory: that branch puts joint 4 outside its
  // limits at the entry, and the check falls back to the planned branch.
  IkBranch planned;
  for (PoseRecord& pose : plan.trajectories[0].poses) {
    if (pose.robot == 1 && pose.at_entry) {
      planned = pose.branch;
      pose.branch.wrist_flip = !pose.branch.wrist_flip;
    }
  }
  const TrajectoryCheck check = VerifyPlan(scene, plan).trajectories[0];
  ASSERT_EQ(check.fallback, "instrument: branch " + ToString(planned)) << check.planned_failure;
  ASSERT_TRUE(check.ok) << check.detail;
  const std::vector<TrajectoryJointPath> paths = RecordJointPaths(scene, plan);
  EXPECT_EQ(paths[0].fallback, check.fallback);
  const RobotJointPath& instrument = paths[0].robots[1];
  ASSERT_EQ(static_cast<int>(instrument.samples.size()), check.samples);
  const Robot& robot = *scene.robots[1].robot;
  for (const JointSample& sample : instrument.samples) {
    EXPECT_TRUE(robot.WithinLimits(sample.q)) << "s " << sample.s;
  }
  EXPECT_EQ(instrument.samples.back().s, 1.0);
}

}  // namespace
}  // namespace roboplace::planner
