// Loading robots from URDF: the shipped robots and the real vendor files load with the right
// chain, limits and geometry; link frames agree with a direct walk of urdfdom's tree; the shipped
// robots reproduce the vendor kinematics; bad files give messages that name the element and value.
#include "roboplace/core/urdf_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "roboplace/core/kinematics.h"
#include "test_support.h"

namespace roboplace {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::DataPath;
using ::testing::HasSubstr;
using testing::MakeTempDir;
using testing::RandomJoints;
using testing::VendorUrdfDir;
using testing::WriteFile;

// The message of the std::runtime_error that `load` throws; fails the test when none is thrown.
template <typename Load>
std::string ErrorOf(Load load) {
  try {
    load();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a std::runtime_error";
  return "";
}

// Sets an environment variable for one scope and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) {
      old_ = old;
    }
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

bool NearPose(const Isometry3& a, const Isometry3& b, double tolerance) {
  return (a.translation() - b.translation()).norm() < tolerance &&
         (a.linear() - b.linear()).norm() < tolerance;
}

// --- An independent oracle: link poses by walking urdfdom's tree, one joint at a time. ---------

Isometry3 FromUrdf(const urdf::Pose& pose) {
  Isometry3 X = Isometry3::Identity();
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

Isometry3 RootToLink(const urdf::ModelInterface& model, const std::string& name,
                     const std::map<std::string, double>& q) {
  Isometry3 X = Isometry3::Identity();
  for (urdf::LinkConstSharedPtr link = model.getLink(name); link->parent_joint;
       link = model.getLink(link->parent_joint->parent_link_name)) {
    const urdf::Joint& joint = *link->parent_joint;
    Isometry3 X_PC = FromUrdf(joint.parent_to_joint_origin_transform);
    if (joint.type != urdf::Joint::FIXED) {
      const Vector3 axis = Vector3(joint.axis.x, joint.axis.y, joint.axis.z).normalized();
      X_PC.rotate(Eigen::AngleAxisd(q.at(joint.name), axis));
    }
    X = X_PC * X;
  }
  return X;
}

struct RobotCase {
  std::string path;
  RobotLoadOptions options;
};

std::vector<RobotCase> ShippedRobots() {
  std::vector<RobotCase> cases;
  for (const auto& entry : fs::directory_iterator(DataPath("robots"))) {
    if (entry.path().extension() == ".urdf") {
      cases.push_back({entry.path().string(), {}});
    }
  }
  std::sort(cases.begin(), cases.end(),
            [](const RobotCase& a, const RobotCase& b) { return a.path < b.path; });
  return cases;
}

std::vector<RobotCase> VendorRobots() {
  std::vector<RobotCase> cases;
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    return cases;
  }
  for (const char* package : {"kuka_kr6_support", "ur_description"}) {
    for (const auto& entry : fs::directory_iterator(fs::path(vendor) / package / "urdf")) {
      if (entry.path().extension() != ".urdf") {
        continue;
      }
      RobotLoadOptions options;
      options.package_paths = {vendor};
      cases.push_back({entry.path().string(), options});
    }
  }
  for (const auto& entry : fs::directory_iterator(fs::path(vendor) / "no_meshes")) {
    RobotLoadOptions options;
    options.kinematics_only = true;
    cases.push_back({entry.path().string(), options});
  }
  std::sort(cases.begin(), cases.end(),
            [](const RobotCase& a, const RobotCase& b) { return a.path < b.path; });
  return cases;
}

// --- The shipped robots. ------------------------------------------------------------------------

struct Datasheet {
  std::string file;
  std::string name;
  std::array<double, 6> lower_deg, upper_deg, velocity_deg_s;
};

TEST(UrdfLoader, LoadsEveryShippedRobotWithItsDatasheetLimits) {
  const std::vector<Datasheet> sheets = {
      {"kuka_kr6r900sixx.urdf",
       "kuka_kr6r900sixx",
       {-170, -190, -120, -185, -120, -350},
       {170, 45, 156, 185, 120, 350},
       {360, 300, 360, 381, 388, 615}},
      {"kuka_kr6r700sixx.urdf",
       "kuka_kr6r700sixx",
       {-170, -190, -120, -185, -120, -350},
       {170, 45, 156, 185, 120, 350},
       {360, 300, 360, 381, 388, 615}},
      {"ur5.urdf",
       "ur5",
       {-360, -360, -180, -360, -360, -360},
       {360, 360, 180, 360, 360, 360},
       {180, 180, 180, 180, 180, 180}},
      {"abb_irb120.urdf",
       "abb_irb120",
       {-165, -110, -110, -160, -120, -400},
       {165, 110, 70, 160, 120, 400},
       {250, 250, 250, 320, 320, 420}},
  };
  for (const Datasheet& sheet : sheets) {
    SCOPED_TRACE(sheet.file);
    const Robot robot = LoadRobotFromUrdf(DataPath("robots/" + sheet.file));
    EXPECT_EQ(robot.name(), sheet.name);
    EXPECT_EQ(robot.base_link(), "base_link");
    EXPECT_EQ(robot.tip_link(), "tool0");
    EXPECT_EQ(robot.source(), DataPath("robots/" + sheet.file));
    for (int k = 0; k < kNumJoints; ++k) {
      SCOPED_TRACE(robot.joint(k).name);
      EXPECT_NEAR(robot.joint(k).limits.lower, DegToRad(sheet.lower_deg[k]), 1e-12);
      EXPECT_NEAR(robot.joint(k).limits.upper, DegToRad(sheet.upper_deg[k]), 1e-12);
      EXPECT_NEAR(robot.joint(k).limits.velocity, DegToRad(sheet.velocity_deg_s[k]), 1e-12);
      EXPECT_FALSE(robot.joint(k).continuous);
      EXPECT_NEAR(robot.joint(k).axis.norm(), 1.0, 1e-15);
    }
  }
}

TEST(UrdfLoader, ShippedRobotsCarryPrimitiveGeometryOnEveryMovingLink) {
  for (const RobotCase& c : ShippedRobots()) {
    SCOPED_TRACE(c.path);
    const Robot robot = LoadRobotFromUrdf(c.path, c.options);
    std::array<int, kNumJoints + 1> shapes_per_frame{};
    for (const ChainLink& link : robot.links()) {
      for (const PlacedShape& placed : link.collision) {
        EXPECT_NE(placed.shape.kind, ShapeKind::kMesh) << link.name;
        EXPECT_GT(BoundingRadius(placed), 0.0) << link.name;
        ++shapes_per_frame[link.frame];
      }
    }
    for (int frame = 0; frame <= kNumJoints; ++frame) {
      EXPECT_GT(shapes_per_frame[frame], 0) << "frame " << frame;
    }
  }
}

// Primitive radii sized to the real arms.
TEST(UrdfLoader, ShippedArmLinksHaveRealisticRadii) {
  auto radii = [](const std::string& file) {
    std::vector<double> r;
    const Robot robot = LoadRobotFromUrdf(DataPath("robots/" + file));
    for (const ChainLink& link : robot.links()) {
      if (link.frame < 2 || link.frame > 4) {
        continue;  // Upper arm, elbow, forearm.
      }
      for (const PlacedShape& placed : link.collision) {
        r.push_back(placed.shape.radius);
      }
    }
    return r;
  };
  for (double r : radii("kuka_kr6r900sixx.urdf")) {
    EXPECT_GE(r, 0.055);
    EXPECT_LE(r, 0.1);
  }
  for (double r : radii("ur5.urdf")) {
    EXPECT_GE(r, 0.045);
    EXPECT_LE(r, 0.06);
  }
}

TEST(UrdfLoader, ShippedRobotsReproduceTheVendorKinematics) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    GTEST_SKIP() << "no ../shared/vendor-urdf";
  }
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"kuka_kr6r900sixx.urdf", "kuka_kr6_support/urdf/kr6r900sixx.urdf"},
      {"kuka_kr6r700sixx.urdf", "kuka_kr6_support/urdf/kr6r700sixx.urdf"},
      {"ur5.urdf", "ur_description/urdf/ur5.urdf"},
      {"abb_irb120.urdf", "no_meshes/irb120_3_58.urdf"},
  };
  RobotLoadOptions kinematics_only;
  kinematics_only.kinematics_only = true;
  std::mt19937 rng{42};
  for (const auto& [ours, theirs] : pairs) {
    SCOPED_TRACE(ours);
    const Robot robot = LoadRobotFromUrdf(DataPath("robots/" + ours));
    const Robot reference = LoadRobotFromUrdf(vendor + "/" + theirs, kinematics_only);
    for (int k = 0; k < kNumJoints; ++k) {
      // The ABB vendor file rounds its limits to 1e-5 rad.
      EXPECT_NEAR(robot.joint(k).limits.lower, reference.joint(k).limits.lower, 1e-5);
      EXPECT_NEAR(robot.joint(k).limits.upper, reference.joint(k).limits.upper, 1e-5);
      EXPECT_NEAR(robot.joint(k).limits.velocity, reference.joint(k).limits.velocity, 1e-5);
    }
    KinematicState ours_state, theirs_state;
    for (int i = 0; i < 1000; ++i) {
      const JointVector q = RandomJoints(robot, rng);
      ForwardKinematics(robot, q, &ours_state);
      ForwardKinematics(reference, q, &theirs_state);
      // 1e-9: the UR vendor file writes pi/2 as 1.570796327.
      ASSERT_TRUE(NearPose(ours_state.X_BT, theirs_state.X_BT, 1e-9))
          << "q = " << q.transpose() << "\nours\n"
          << ours_state.X_BT.matrix() << "\nvendor\n"
          << theirs_state.X_BT.matrix();
      for (int k = 0; k < kNumJoints; ++k) {
        ASSERT_LT((ours_state.p_BJ[k] - theirs_state.p_BJ[k]).norm(), 1e-9) << "joint " << k + 1;
      }
    }
  }
}

// Every link frame the loader reports, placed by FK, against a direct walk of urdfdom's tree.
TEST(UrdfLoader, LinkFramesAgreeWithUrdfdomTree) {
  std::vector<RobotCase> cases = ShippedRobots();
  for (const RobotCase& c : VendorRobots()) {
    cases.push_back(c);
  }
  std::mt19937 rng{42};
  for (const RobotCase& c : cases) {
    SCOPED_TRACE(c.path);
    const Robot robot = LoadRobotFromUrdf(c.path, c.options);
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(c.path);
    ASSERT_TRUE(model);
    KinematicState state;
    std::vector<Isometry3> X_BL;
    for (int i = 0; i < 50; ++i) {
      const JointVector q = RandomJoints(robot, rng);
      std::map<std::string, double> q_by_name;
      for (const auto& [name, joint] : model->joints_) {
        q_by_name[name] = 0.0;
      }
      for (int k = 0; k < kNumJoints; ++k) {
        q_by_name[robot.joint(k).name] = q[k];
      }
      ForwardKinematics(robot, q, &state);
      LinkPoses(robot, state, &X_BL);
      const Isometry3 X_RB = RootToLink(*model, robot.base_link(), q_by_name);
      for (std::size_t l = 0; l < robot.links().size(); ++l) {
        const Isometry3 expected =
            X_RB.inverse() * RootToLink(*model, robot.links()[l].name, q_by_name);
        ASSERT_TRUE(NearPose(X_BL[l], expected, 1e-12)) << robot.links()[l].name;
      }
      const Isometry3 X_BF = X_RB.inverse() * RootToLink(*model, robot.tip_link(), q_by_name);
      ASSERT_TRUE(NearPose(state.X_BF, X_BF, 1e-12));
    }
  }
}

TEST(UrdfLoader, ListsEveryChainLinkAndEveryLinkWithGeometry) {
  const Robot robot = LoadRobotFromUrdf(DataPath("robots/kuka_kr6r900sixx.urdf"));
  std::map<std::string, int> frame_of;
  for (const ChainLink& link : robot.links()) {
    frame_of[link.name] = link.frame;
  }
  const std::map<std::string, int> expected = {
      {"base_link", 0}, {"link_1", 1}, {"link_2", 2}, {"link_3", 3}, {"link_4", 4},
      {"link_5", 5},    {"link_6", 6}, {"flange", 6}, {"tool0", 6}};  // `base` has no geometry and
                                                                      // is off the chain.
  EXPECT_EQ(frame_of, expected);
}

TEST(UrdfLoader, AttachesAToolFromYaml) {
  RobotLoadOptions options;
  options.tool_file = DataPath("tools/guide_tube.yaml");
  const Robot robot = LoadRobotFromUrdf(DataPath("robots/ur5.urdf"), options);
  EXPECT_EQ(robot.tool().name, "guide tube");
  EXPECT_TRUE(robot.tool().X_FT.isApprox(LoadToolYaml(options.tool_file).X_FT, 1e-15));
  EXPECT_FALSE(robot.tool().geometry.empty());
  const JointVector q = (JointVector() << 0.1, -1.2, 1.3, -0.4, 0.5, 0.6).finished();
  KinematicState state;
  ForwardKinematics(robot, q, &state);
  EXPECT_TRUE(NearPose(state.X_BT, state.X_BF * robot.tool().X_FT, 1e-15));
}

// --- The vendor URDFs. --------------------------------------------------------------------------

TEST(UrdfLoader, LoadsEveryVendorUrdfUnmodifiedWithItsCollisionMeshes) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    GTEST_SKIP() << "no ../shared/vendor-urdf";
  }
  int robots = 0;
  for (const RobotCase& c : VendorRobots()) {
    if (c.options.kinematics_only) {
      continue;
    }
    SCOPED_TRACE(c.path);
    ++robots;
    const Robot robot = LoadRobotFromUrdf(c.path, c.options);
    EXPECT_EQ(robot.base_link(), "base_link");
    EXPECT_EQ(robot.tip_link(), "tool0");
    std::array<int, kNumJoints + 1> meshes_per_frame{};
    for (const ChainLink& link : robot.links()) {
      for (const PlacedShape& placed : link.collision) {
        ASSERT_EQ(placed.shape.kind, ShapeKind::kMesh);
        ASSERT_TRUE(placed.shape.mesh);
        EXPECT_GT(placed.shape.mesh->triangles.size(), 10u);
        EXPECT_THAT(placed.shape.mesh->source, HasSubstr(vendor));
        // Metres: no arm link is bigger than a metre or smaller than a centimetre.
        EXPECT_LT(BoundingRadius(placed), 1.0) << link.name;
        EXPECT_GT(BoundingRadius(placed), 0.01) << link.name;
        ++meshes_per_frame[link.frame];
      }
    }
    for (int frame = 0; frame <= kNumJoints; ++frame) {
      EXPECT_EQ(meshes_per_frame[frame], 1) << "frame " << frame;
    }
  }
  EXPECT_EQ(robots, 4);
}

TEST(UrdfLoader, VendorLimitsAndVelocitiesAreRead) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    GTEST_SKIP() << "no ../shared/vendor-urdf";
  }
  RobotLoadOptions options;
  options.package_paths = {vendor};
  const Robot ur5 = LoadRobotFromUrdf(vendor + "/ur_description/urdf/ur5.urdf", options);
  EXPECT_EQ(ur5.joint(0).name, "shoulder_pan_joint");
  EXPECT_EQ(ur5.joint(5).name, "wrist_3_joint");
  EXPECT_DOUBLE_EQ(ur5.joint(2).limits.upper, kPi);
  EXPECT_DOUBLE_EQ(ur5.joint(5).limits.velocity, kPi);
  // The UR base collision mesh hangs off base_link_inertia, rotated pi about z from base_link.
  bool found = false;
  for (const ChainLink& link : ur5.links()) {
    if (link.name != "base_link_inertia") {
      continue;
    }
    found = true;
    EXPECT_EQ(link.frame, 0);
    EXPECT_TRUE(NearPose(link.X_AL, Isometry3(Eigen::AngleAxisd(kPi, Vector3::UnitZ())), 1e-12));
  }
  EXPECT_TRUE(found);
}

TEST(UrdfLoader, ResolvesPackagesThroughRosPackagePath) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    GTEST_SKIP() << "no ../shared/vendor-urdf";
  }
  const std::string urdf = vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf";
  {
    ScopedEnv env("ROS_PACKAGE_PATH", "/nonexistent:" + vendor);
    EXPECT_NO_THROW(LoadRobotFromUrdf(urdf));
  }
  {
    // An entry may also be the package folder itself.
    ScopedEnv env("ROS_PACKAGE_PATH", vendor + "/kuka_kr6_support/");
    EXPECT_NO_THROW(LoadRobotFromUrdf(urdf));
  }
  {
    ScopedEnv env("ROS_PACKAGE_PATH", "");
    EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(urdf); }),
                AllOf(HasSubstr(urdf + ": link 'base_link'"),
                      HasSubstr("package://kuka_kr6_support/meshes/kr6_agilus/collision/"
                                "base_link.stl"),
                      HasSubstr("ROS_PACKAGE_PATH is unset")));
  }
}

TEST(UrdfLoader, VendorFilesWithoutMeshesNameTheMissingMeshAndLoadKinematicsOnly) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) {
    GTEST_SKIP() << "no ../shared/vendor-urdf";
  }
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(vendor) / "no_meshes")) {
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    ++files;
    RobotLoadOptions options;
    options.package_paths = {vendor};
    ScopedEnv env("ROS_PACKAGE_PATH", "");
    EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
                AllOf(HasSubstr(path + ": link 'base_link': collision[0]"),
                      HasSubstr("collision mesh not found: package://"),
                      HasSubstr("/collision/base_link.stl")));
    options.kinematics_only = true;
    const Robot robot = LoadRobotFromUrdf(path, options);
    EXPECT_EQ(robot.tip_link(), "tool0");
    for (const ChainLink& link : robot.links()) {
      EXPECT_TRUE(link.collision.empty()) << link.name;
    }
  }
  EXPECT_EQ(files, 4);
}

// --- Small hand-written URDFs. ------------------------------------------------------------------

struct JointSpec {
  std::string name;
  std::string type = "revolute";
  std::string origin = R"(<origin xyz="0 0 0.1" rpy="0 0 0"/>)";
  std::string axis = R"(<axis xyz="0 1 0"/>)";
  std::string limit = R"(<limit lower="-2" upper="2" velocity="3" effort="0"/>)";
};

// base_link -> link_1 -> ... -> tool0: joint i joins the previous link to link_i (the last child
// is tool0). `extra` is pasted inside <robot>.
std::string ChainUrdf(const std::vector<JointSpec>& joints, const std::string& extra = "",
                      const std::map<std::string, std::string>& link_bodies = {}) {
  std::vector<std::string> links = {"base_link"};
  for (std::size_t i = 1; i <= joints.size(); ++i) {
    links.push_back(i == joints.size() ? "tool0" : "link_" + std::to_string(i));
  }
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"test_arm\">\n";
  for (const std::string& link : links) {
    const auto body = link_bodies.find(link);
    xml += "  <link name=\"" + link + "\">" + (body == link_bodies.end() ? "" : body->second) +
           "</link>\n";
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointSpec& j = joints[i];
    xml += "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n    <parent link=\"" +
           links[i] + "\"/><child link=\"" + links[i + 1] + "\"/>\n    " + j.origin + j.axis +
           (j.type == "fixed" ? "" : j.limit) + "\n  </joint>\n";
  }
  return xml + extra + "</robot>\n";
}

std::vector<JointSpec> SixJoints() {
  std::vector<JointSpec> joints;
  for (int k = 1; k <= 6; ++k) {
    joints.push_back({"joint_" + std::to_string(k)});
  }
  joints.push_back({"joint_6-tool0", "fixed"});
  return joints;
}

// Writes the URDF into a fresh folder and returns its path.
std::string WriteUrdf(const std::string& xml, const std::string& name = "arm.urdf") {
  const std::string path = MakeTempDir() + "/" + name;
  WriteFile(path, xml);
  return path;
}

// A regular tetrahedron of edge 0.1 m, ASCII STL (12 corners, 4 distinct).
std::string TetrahedronStl() {
  const char* corners[4] = {"0 0 0", "0.1 0 0", "0 0.1 0", "0 0 0.1"};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string stl = "solid tetra\n";
  for (const auto& f : faces) {
    stl += " facet normal 0 0 0\n  outer loop\n";
    for (int v : f) {
      stl += std::string("   vertex ") + corners[v] + "\n";
    }
    stl += "  endloop\n endfacet\n";
  }
  return stl + "endsolid tetra\n";
}

TEST(UrdfLoader, FoldsFixedJointsIntoTheNextJointAndTheTip) {
  std::vector<JointSpec> joints = SixJoints();
  // A fixed joint between joints 2 and 3, and a tool frame after the flange.
  joints.insert(joints.begin() + 2,
                {"elbow_offset", "fixed", R"(<origin xyz="0.3 0 0" rpy="0 0 0.5"/>)"});
  joints.push_back(
      {"flange-tcp", "fixed", R"(<origin xyz="0 0 0.05" rpy="0 1.5707963267948966 0"/>)"});
  const std::string path = WriteUrdf(ChainUrdf(joints));
  const Robot robot = LoadRobotFromUrdf(path);
  EXPECT_EQ(robot.joint(2).name, "joint_3");
  const Isometry3 expected_X_PJ =
      MakePose({0.3, 0, 0}, {0, 0, 0.5}) * MakePose({0, 0, 0.1}, {0, 0, 0});
  EXPECT_TRUE(NearPose(robot.joint(2).X_PJ, expected_X_PJ, 1e-14));
  // joint_6-tool0 (0.1 along z, the JointSpec default) then flange-tcp.
  const Isometry3 expected_X_L6F =
      MakePose({0, 0, 0.1}, {0, 0, 0}) * MakePose({0, 0, 0.05}, {0, kPi / 2, 0});
  EXPECT_TRUE(NearPose(robot.X_L6F(), expected_X_L6F, 1e-14));
  EXPECT_EQ(robot.tip_link(), "tool0");
}

TEST(UrdfLoader, NormalizesAxesAndGivesContinuousJointsPlusMinusPi) {
  std::vector<JointSpec> joints = SixJoints();
  joints[1].axis = R"(<axis xyz="0 0 2"/>)";
  joints[3].type = "continuous";
  joints[3].limit = R"(<limit velocity="4.5" effort="1"/>)";
  joints[4].type = "continuous";
  joints[4].limit = "";
  const Robot robot = LoadRobotFromUrdf(WriteUrdf(ChainUrdf(joints)));
  EXPECT_TRUE(robot.joint(1).axis.isApprox(Vector3::UnitZ(), 1e-15));
  EXPECT_TRUE(robot.joint(3).continuous);
  EXPECT_DOUBLE_EQ(robot.joint(3).limits.lower, -kPi);
  EXPECT_DOUBLE_EQ(robot.joint(3).limits.upper, kPi);
  EXPECT_DOUBLE_EQ(robot.joint(3).limits.velocity, 4.5);
  EXPECT_DOUBLE_EQ(robot.joint(4).limits.velocity, 0.0);
  EXPECT_DOUBLE_EQ(robot.joint(0).limits.velocity, 3.0);
}

TEST(UrdfLoader, ReadsPrimitiveShapesAndMeshesByEveryKindOfPath) {
  const std::string dir = MakeTempDir();
  fs::create_directories(dir + "/urdf");
  fs::create_directories(dir + "/pkgs/my_pkg/meshes");
  WriteFile(dir + "/urdf/tetra.stl", TetrahedronStl());
  WriteFile(dir + "/pkgs/my_pkg/meshes/tetra.stl", TetrahedronStl());
  const std::map<std::string, std::string> bodies = {
      {"base_link",
       R"(<collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.3 0.1"/></geometry></collision>)"},
      {"link_1",
       R"(<collision><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
          <collision><geometry><sphere radius="0.07"/></geometry></collision>)"},
      {"link_2",
       R"(<collision><geometry><mesh filename="tetra.stl" scale="2 2 2"/></geometry></collision>)"},
      {"link_3",
       R"(<collision><geometry><mesh filename="file://tetra.stl"/></geometry></collision>)"},
      {"link_4",
       R"(<collision><geometry><mesh filename="package://my_pkg/meshes/tetra.stl"/></geometry></collision>
          <visual><geometry><mesh filename="package://my_pkg/meshes/missing_visual.dae"/></geometry></visual>)"},
  };
  const std::string path = dir + "/urdf/arm.urdf";
  WriteFile(path, ChainUrdf(SixJoints(), "", bodies));
  RobotLoadOptions options;
  options.package_paths = {dir + "/pkgs"};
  const Robot robot = LoadRobotFromUrdf(path, options);
  std::map<std::string, std::vector<PlacedShape>> shapes;
  for (const ChainLink& link : robot.links()) {
    shapes[link.name] = link.collision;
  }
  ASSERT_EQ(shapes["base_link"].size(), 1u);
  EXPECT_EQ(shapes["base_link"][0].shape.kind, ShapeKind::kBox);
  EXPECT_TRUE(shapes["base_link"][0].shape.size.isApprox(Vector3(0.2, 0.3, 0.1)));
  EXPECT_NEAR(shapes["base_link"][0].X_LS.translation().z(), 0.05, 1e-15);
  ASSERT_EQ(shapes["link_1"].size(), 2u);
  EXPECT_EQ(shapes["link_1"][0].shape.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(shapes["link_1"][0].shape.radius, 0.05);
  EXPECT_DOUBLE_EQ(shapes["link_1"][0].shape.length, 0.4);
  EXPECT_EQ(shapes["link_1"][1].shape.kind, ShapeKind::kSphere);
  for (const char* link : {"link_2", "link_3", "link_4"}) {
    ASSERT_EQ(shapes[link].size(), 1u) << link;
    const Shape& shape = shapes[link][0].shape;
    ASSERT_EQ(shape.kind, ShapeKind::kMesh) << link;
    EXPECT_EQ(shape.mesh->triangles.size(), 4u) << link;
    EXPECT_EQ(shape.mesh->vertices.size(), 4u) << link;  // Identical corners joined.
  }
  // The relative path resolved against the URDF folder, the package one against the package.
  EXPECT_EQ(fs::path(shapes["link_2"][0].shape.mesh->source), fs::path(dir + "/urdf/tetra.stl"));
  EXPECT_EQ(fs::path(shapes["link_4"][0].shape.mesh->source),
            fs::path(dir + "/pkgs/my_pkg/meshes/tetra.stl"));
  // The scale is applied.
  double extent = 0.0;
  for (const Vector3& v : shapes["link_2"][0].shape.mesh->vertices) {
    extent = std::max(extent, v.norm());
  }
  EXPECT_NEAR(extent, 0.2, 1e-8);  // Meshes are read in single precision.

  // Kinematics only skips meshes altogether but keeps primitives.
  options.kinematics_only = true;
  const Robot bare = LoadRobotFromUrdf(path, options);
  for (const ChainLink& link : bare.links()) {
    for (const PlacedShape& placed : link.collision) {
      EXPECT_NE(placed.shape.kind, ShapeKind::kMesh);
    }
  }
}

TEST(UrdfLoader, RobotsOfOneMeshFileShareItWhileHeldAndReadItAgainWhenItChanges) {
  const std::string dir = MakeTempDir();
  WriteFile(dir + "/tetra.stl", TetrahedronStl());
  const std::map<std::string, std::string> bodies = {
      {"link_2", R"(<collision><geometry><mesh filename="tetra.stl"/></geometry></collision>)"},
      {"link_3",
       R"(<collision><geometry><mesh filename="tetra.stl" scale="2 2 2"/></geometry></collision>)"}};
  const std::string path = dir + "/arm.urdf";
  WriteFile(path, ChainUrdf(SixJoints(), "", bodies));
  // The mesh of a link, by link name.
  auto mesh_of = [](const Robot& robot, const std::string& name) {
    for (const ChainLink& link : robot.links()) {
      if (link.name == name && !link.collision.empty()) return link.collision[0].shape.mesh;
    }
    return std::shared_ptr<const TriangleMesh>();
  };
  const Robot first = LoadRobotFromUrdf(path);
  const Robot second = LoadRobotFromUrdf(path);
  ASSERT_NE(mesh_of(first, "link_2"), nullptr);
  ASSERT_NE(mesh_of(first, "link_3"), nullptr);
  EXPECT_EQ(mesh_of(first, "link_2"), mesh_of(second, "link_2"));
  EXPECT_EQ(mesh_of(first, "link_3"), mesh_of(second, "link_3"));
  EXPECT_NE(mesh_of(first, "link_2"), mesh_of(first, "link_3"));  // Another scale.

  // An edited file (another size) is read again: the new robot has the new mesh, the old ones
  // keep theirs.
  std::string taller = TetrahedronStl();
  for (std::size_t at = taller.find("0 0 0.1"); at != std::string::npos;
       at = taller.find("0 0 0.1", at + 8)) {
    taller.replace(at, 7, "0 0 0.25");
  }
  WriteFile(dir + "/tetra.stl", taller);
  const Robot third = LoadRobotFromUrdf(path);
  ASSERT_NE(mesh_of(third, "link_2"), nullptr);
  EXPECT_NE(mesh_of(third, "link_2"), mesh_of(first, "link_2"));
  double height = 0.0;
  for (const Vector3& v : mesh_of(third, "link_2")->vertices) height = std::max(height, v.z());
  EXPECT_NEAR(height, 0.25, 1e-7);
  for (const Vector3& v : mesh_of(first, "link_2")->vertices) EXPECT_LE(v.z(), 0.1 + 1e-7);
}

TEST(UrdfLoader, KeepsLinksFixedToTheBaseFromAboveAndBelow) {
  // A world link above base_link and a pedestal below it, both fixed: both ride with frame 0.
  const std::string extra = R"(
  <link name="world"><collision><geometry><box size="1 1 0.01"/></geometry></collision></link>
  <joint name="world-base" type="fixed"><parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/></joint>
  <link name="pedestal"><collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision></link>
  <joint name="base-pedestal" type="fixed"><parent link="base_link"/><child link="pedestal"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/></joint>
  <link name="camera"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="link_3-camera" type="fixed"><parent link="link_3"/><child link="camera"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/></joint>)";
  RobotLoadOptions options;
  options.base_link = "base_link";
  const Robot robot = LoadRobotFromUrdf(WriteUrdf(ChainUrdf(SixJoints(), extra)), options);
  std::map<std::string, const ChainLink*> by_name;
  for (const ChainLink& link : robot.links()) {
    by_name[link.name] = &link;
  }
  ASSERT_TRUE(by_name.count("world") && by_name.count("pedestal") && by_name.count("camera"));
  EXPECT_EQ(by_name["world"]->frame, 0);
  EXPECT_NEAR(by_name["world"]->X_AL.translation().z(), -0.8, 1e-15);
  EXPECT_EQ(by_name["pedestal"]->frame, 0);
  EXPECT_NEAR(by_name["pedestal"]->X_AL.translation().z(), -0.1, 1e-15);
  EXPECT_EQ(by_name["camera"]->frame, 3);
  EXPECT_NEAR(by_name["camera"]->X_AL.translation().x(), 0.05, 1e-15);

  // Without a base option the root (world) is the base.
  const Robot from_root = LoadRobotFromUrdf(WriteUrdf(ChainUrdf(SixJoints(), extra)));
  EXPECT_EQ(from_root.base_link(), "world");
  EXPECT_NEAR(from_root.joint(0).X_PJ.translation().z(), 0.9, 1e-15);
}

TEST(UrdfLoader, PicksTheSingleMovingLeafWhenThereIsNoTool0) {
  std::string xml = ChainUrdf(SixJoints());
  xml = std::regex_replace(xml, std::regex("tool0"), "tcp");
  // A leaf fixed to the base (like ROS-Industrial's `base`) is not a candidate tip.
  xml.insert(xml.find("</robot>"), R"(<link name="base"/><joint name="base_link-base" type="fixed">
    <parent link="base_link"/><child link="base"/></joint>)");
  const Robot robot = LoadRobotFromUrdf(WriteUrdf(xml));
  EXPECT_EQ(robot.tip_link(), "tcp");
}

// --- Error messages. ----------------------------------------------------------------------------

TEST(UrdfLoaderErrors, MalformedXmlNamesTheFileAndLine) {
  const std::string path = WriteUrdf("<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n");
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              AllOf(HasSubstr(path + ": malformed XML at line"), HasSubstr("column")));
  const std::string not_robot = WriteUrdf("<sdf version=\"1.6\"/>");
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(not_robot); }),
              HasSubstr(not_robot + ": root element is <sdf>, expected <robot>"));
}

TEST(UrdfLoaderErrors, MissingFileIsNamed) {
  EXPECT_THAT(ErrorOf([] { LoadRobotFromUrdf("/nonexistent/arm.urdf"); }),
              HasSubstr("/nonexistent/arm.urdf: URDF file not found"));
}

TEST(UrdfLoaderErrors, RevoluteJointWithoutLimitIsNamed) {
  std::vector<JointSpec> joints = SixJoints();
  joints[2].limit = "";
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_3' is revolute but has no <limit> element"));
}

TEST(UrdfLoaderErrors, RevoluteJointWithZeroLimitsIsNamed) {
  std::vector<JointSpec> joints = SixJoints();
  joints[1].limit = R"(<limit velocity="1" effort="1"/>)";
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_2' is revolute but has no position limits "
                               "(lower = upper = 0)"));
}

TEST(UrdfLoaderErrors, InvertedLimitsAreNamed) {
  std::vector<JointSpec> joints = SixJoints();
  joints[4].limit = R"(<limit lower="1.5" upper="-1.5" velocity="1" effort="1"/>)";
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_5': lower limit 1.5 is not below upper limit -1.5"));
}

TEST(UrdfLoaderErrors, PrismaticJointIsNamed) {
  std::vector<JointSpec> joints = SixJoints();
  joints[3] = {"slider", "prismatic"};
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": chain base_link -> tool0: joint 'slider' is prismatic; only "
                               "revolute joints are supported"));
}

TEST(UrdfLoaderErrors, FloatingAndPlanarJointsAreNamed) {
  for (const char* type : {"floating", "planar"}) {
    std::vector<JointSpec> joints = SixJoints();
    joints[0] = {"mobile_base", type, R"(<origin xyz="0 0 0"/>)", "", ""};
    const std::string path = WriteUrdf(ChainUrdf(joints));
    EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
                HasSubstr(path + ": chain base_link -> tool0: joint 'mobile_base' is " + type));
  }
}

TEST(UrdfLoaderErrors, FiveRevoluteJointsAreListed) {
  std::vector<JointSpec> joints = SixJoints();
  joints.erase(joints.begin() + 5);
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": chain base_link -> tool0 has 5 revolute joints (joint_1, "
                               "joint_2, joint_3, joint_4, joint_5); exactly 6 are needed"));
}

TEST(UrdfLoaderErrors, SevenRevoluteJointsAreListed) {
  std::vector<JointSpec> joints = SixJoints();
  joints.insert(joints.begin() + 6, {"joint_7"});
  const std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": chain base_link -> tool0 has 7 revolute joints (joint_1, "
                               "joint_2, joint_3, joint_4, joint_5, joint_6, joint_7)"));
}

TEST(UrdfLoaderErrors, MissingMeshNamesTheFileAndTheLink) {
  const std::map<std::string, std::string> bodies = {
      {"link_2",
       R"(<collision><geometry><mesh filename="meshes/upper_arm.stl"/></geometry></collision>)"}};
  const std::string path = WriteUrdf(ChainUrdf(SixJoints(), "", bodies));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              AllOf(HasSubstr(path + ": link 'link_2': collision[0]: collision mesh not found: "
                                     "meshes/upper_arm.stl"),
                    HasSubstr((fs::path(path).parent_path() / "meshes/upper_arm.stl").string())));
  RobotLoadOptions options;
  options.kinematics_only = true;
  EXPECT_NO_THROW(LoadRobotFromUrdf(path, options));
}

TEST(UrdfLoaderErrors, MissingPackageMeshNamesWhereItLooked) {
  const std::string packages = MakeTempDir();
  fs::create_directories(packages + "/arm_support");
  const std::map<std::string, std::string> bodies = {
      {"link_5",
       R"(<collision><geometry><mesh filename="package://arm_support/meshes/wrist.stl"/></geometry></collision>)"}};
  const std::string path = WriteUrdf(ChainUrdf(SixJoints(), "", bodies));
  RobotLoadOptions options;
  options.package_paths = {packages};
  ScopedEnv env("ROS_PACKAGE_PATH", "");
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              AllOf(HasSubstr(path + ": link 'link_5': collision[0]: collision mesh not found: "
                                     "package://arm_support/meshes/wrist.stl"),
                    HasSubstr(packages + "/arm_support/meshes/wrist.stl")));
  options.package_paths = {MakeTempDir()};
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              HasSubstr("package 'arm_support' is in none of: " + options.package_paths[0]));
}

TEST(UrdfLoaderErrors, UnreadableMeshNamesTheFileAndTheLink) {
  const std::string dir = MakeTempDir();
  WriteFile(dir + "/broken.stl", "this is not an STL file");
  const std::map<std::string, std::string> bodies = {
      {"link_1", R"(<collision><geometry><mesh filename="broken.stl"/></geometry></collision>)"}};
  const std::string path = dir + "/arm.urdf";
  WriteFile(path, ChainUrdf(SixJoints(), "", bodies));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path +
                        ": link 'link_1': collision[0]: cannot load collision mesh "
                        "'broken.stl': " +
                        dir + "/broken.stl"));
}

TEST(UrdfLoaderErrors, MeshEscapingItsPackageIsRefused) {
  const std::map<std::string, std::string> bodies = {
      {"link_1",
       R"(<collision><geometry><mesh filename="package://arm_support/../../etc/passwd"/></geometry></collision>)"}};
  const std::string path = WriteUrdf(ChainUrdf(SixJoints(), "", bodies));
  RobotLoadOptions options;
  options.package_paths = {MakeTempDir()};
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              HasSubstr(path + ": link 'link_1': collision[0]: mesh "
                               "'package://arm_support/../../etc/passwd' escapes its package "
                               "folder 'arm_support'"));
}

TEST(UrdfLoaderErrors, NonFiniteOriginNamesTheJointAndValue) {
  std::vector<JointSpec> joints = SixJoints();
  joints[1].origin = R"(<origin xyz="0 nan 0.1" rpy="0 0 0"/>)";
  std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_2' origin xyz: not a finite number: 'nan'"));
  joints = SixJoints();
  joints[4].origin = R"(<origin xyz="0 0 0.1" rpy="0 -inf 0"/>)";
  path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_5' origin rpy: not a finite number: '-inf'"));
  joints = SixJoints();
  joints[0].origin = R"(<origin xyz="0 0 1e999"/>)";
  path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_1' origin xyz: not a finite number: '1e999'"));
}

TEST(UrdfLoaderErrors, NonFiniteLinkOriginNamesTheLinkAndValue) {
  const std::map<std::string, std::string> bodies = {
      {"link_3",
       R"(<collision><origin xyz="0 0 0" rpy="NaN 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>)"}};
  const std::string path = WriteUrdf(ChainUrdf(SixJoints(), "", bodies));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": link 'link_3' collision origin rpy: not a finite number: 'NaN'"));
}

TEST(UrdfLoaderErrors, NonFiniteOrZeroAxisIsNamed) {
  std::vector<JointSpec> joints = SixJoints();
  joints[3].axis = R"(<axis xyz="0 0 0"/>)";
  std::string path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_4': axis xyz is zero: (0 0 0)"));
  joints = SixJoints();
  joints[5].axis = R"(<axis xyz="1 nan 0"/>)";
  path = WriteUrdf(ChainUrdf(joints));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": joint 'joint_6' axis xyz: not a finite number: 'nan'"));
}

TEST(UrdfLoaderErrors, BadPrimitiveSizeIsNamed) {
  const std::map<std::string, std::string> bodies = {
      {"link_2",
       R"(<collision><geometry><cylinder radius="0" length="0.3"/></geometry></collision>)"}};
  const std::string path = WriteUrdf(ChainUrdf(SixJoints(), "", bodies));
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": link 'link_2': collision[0]: cylinder radius must be positive, "
                               "got 0"));
}

TEST(UrdfLoaderErrors, TipNotBelowBaseIsNamed) {
  const std::string path = WriteUrdf(ChainUrdf(SixJoints()));
  RobotLoadOptions options;
  options.base_link = "link_3";
  options.tip_link = "link_1";
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              HasSubstr(path + ": tip link 'link_1' is not below base link 'link_3' (from the tip "
                               "up: link_1 <- base_link)"));
  options.tip_link = "link_3";
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              HasSubstr(path + ": tip link 'link_3' is the base link"));
}

TEST(UrdfLoaderErrors, UnknownBaseOrTipLinkIsNamed) {
  const std::string path = WriteUrdf(ChainUrdf(SixJoints()));
  RobotLoadOptions options;
  options.base_link = "pedestal";
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              AllOf(HasSubstr(path + ": base link 'pedestal' not found"),
                    HasSubstr("(links: base_link, link_1, link_2")));
  options.base_link = "";
  options.tip_link = "gripper";
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path, options); }),
              HasSubstr(path + ": tip link 'gripper' not found"));
}

TEST(UrdfLoaderErrors, SeveralLeavesWithoutTool0AreListed) {
  std::string xml = std::regex_replace(ChainUrdf(SixJoints()), std::regex("tool0"), "tcp");
  xml.insert(xml.find("</robot>"), R"(<link name="camera"/><joint name="cam" type="fixed">
    <parent link="link_4"/><child link="camera"/></joint>)");
  const std::string path = WriteUrdf(xml);
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdf(path); }),
              HasSubstr(path + ": no 'tool0' link and several leaf links below 'base_link' "
                               "(camera, tcp); choose one as the tip link"));
}

TEST(UrdfLoaderErrors, UrdfdomRejectionsAreReportedNotPrinted) {
  // Two links of the same name: urdfdom refuses the model; its console message is captured.
  std::string xml = ChainUrdf(SixJoints());
  xml.insert(xml.find("</robot>"), "<link name=\"link_2\"/>");
  const std::string path = WriteUrdf(xml);
  ::testing::internal::CaptureStderr();
  const std::string error = ErrorOf([&] { LoadRobotFromUrdf(path); });
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(error, AllOf(HasSubstr(path + ": not a valid URDF: "), HasSubstr("link_2")));
  EXPECT_EQ(printed, "");
}

TEST(UrdfLoaderErrors, LoadFromStringUsesTheSourceInMessages) {
  std::vector<JointSpec> joints = SixJoints();
  joints[3] = {"slider", "prismatic"};
  EXPECT_THAT(ErrorOf([&] { LoadRobotFromUrdfString(ChainUrdf(joints), "inline.urdf"); }),
              HasSubstr("inline.urdf: chain base_link -> tool0: joint 'slider' is prismatic"));
}

}  // namespace
}  // namespace roboplace
