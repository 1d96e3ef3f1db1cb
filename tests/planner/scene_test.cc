// Scenes from YAML: the shipped scenes load, every key of the format is read, and bad scenes give
// messages naming the file, the key path and the value.
#include "roboplace/planner/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/sha256.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string ErrorOf(const std::string& yaml, const std::string& name = "scene.yaml") {
  const std::string path = testing::MakeTempDir() + "/" + name;
  testing::WriteFile(path, yaml);
  try {
    LoadScene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

// A small valid scene with absolute paths, and the path it will be written to.
std::string MinimalScene(
    const std::string& extra_robot_keys = "",
    const std::string& trajectories = "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n",
    const std::string& tail = "") {
  return "name: minimal\n"
         "robots:\n"
         "  - name: guide\n"
         "    urdf: " +
         testing::DataPath("robots/kuka_kr6r900sixx.urdf") +
         "\n"
         "    tool: " +
         testing::DataPath("tools/guide_tube.yaml") +
         "\n"
         "    role: guide\n" +
         extra_robot_keys +
         "patient:\n  X_WP: {xyz: [0, 0, 1.1], rpy_deg: [0, 0, 0]}\n"
         "trajectories:\n" +
         trajectories + tail;
}

TEST(LoadScene, ReadsTheDefaultScene) {
  const Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  EXPECT_EQ(scene.name, "Phantom A, dual KR6");
  ASSERT_EQ(scene.robots.size(), 2u);
  EXPECT_EQ(scene.robots[0].name, "guide");
  EXPECT_EQ(scene.robots[0].role, RobotRole::kGuide);
  EXPECT_EQ(scene.robots[1].role, RobotRole::kInsert);
  EXPECT_NEAR(scene.robots[0].base_z, 0.8, 1e-15);
  EXPECT_NEAR(scene.robots[1].base_z, 1.0, 1e-15);
  EXPECT_NEAR(scene.robots[0].base_yaw, kPi / 2, 1e-15);
  EXPECT_TRUE(scene.robots[0].posture.automatic);
  ASSERT_TRUE(scene.robots[0].bounds.has_value());
  EXPECT_DOUBLE_EQ(scene.RobotBounds(0).y_max, -0.45);
  EXPECT_TRUE(std::filesystem::path(scene.robots[0].urdf_path).is_absolute());
  ASSERT_NE(scene.robots[0].robot, nullptr);
  EXPECT_EQ(scene.robots[0].robot->tool().name, "guide tube");
  EXPECT_GT(scene.robots[0].characteristic_length, 0.05);
  EXPECT_LT(scene.robots[0].characteristic_length, 2.0);
  EXPECT_EQ(scene.trajectories.size(), 10u);
  EXPECT_EQ(scene.trajectories[3].name, "T4");
  int deep = 0, superficial = 0;
  for (const Trajectory& t : scene.trajectories) {
    const double depth = (t.p_PG - t.p_PE).norm();
    deep += depth > 0.05 && depth <= 0.12;
    superficial += depth < 0.05;
  }
  EXPECT_GE(deep, 4);
  EXPECT_GE(superficial, 4);
  EXPECT_DOUBLE_EQ(scene.weights.k1, 0.1);
  EXPECT_DOUBLE_EQ(scene.weights.k2, 0.6);
  EXPECT_DOUBLE_EQ(scene.weights.k3, 0.3);
  EXPECT_DOUBLE_EQ(scene.weights.k_clearance, 100.0);
  EXPECT_DOUBLE_EQ(scene.weights.clearance_margin, 0.02);
  EXPECT_EQ(scene.options.solver, SolverKind::kAuto);
  EXPECT_EQ(scene.options.starts, 8);
  EXPECT_EQ(scene.options.roll, RollMode::kPerTrajectory);
  ASSERT_EQ(scene.environment.size(), 2u);
  EXPECT_EQ(scene.environment[0].name, "head");
  EXPECT_EQ(scene.environment[0].shape.shape.kind, ShapeKind::kSphere);
  EXPECT_EQ(scene.environment[1].shape.shape.kind, ShapeKind::kBox);
  ASSERT_EQ(scene.allowed_contacts.size(), 3u);
  EXPECT_EQ(scene.allowed_contacts[2].first, "instrument/tool");
  EXPECT_EQ(scene.FindRobot("instrument"), 1);
  EXPECT_EQ(scene.FindRobot("nobody"), -1);
  EXPECT_EQ(scene.FindTrajectory("T10"), 9);
  // Scene, URDF and both tools, keyed relative to the scene's folder.
  ASSERT_EQ(scene.input_checksums.size(), 4u);
  EXPECT_EQ(scene.input_checksums.at("../tools/drill.yaml"),
            Sha256FileHex(testing::DataPath("tools/drill.yaml")));
  EXPECT_EQ(scene.input_checksums.at("phantom_dual_kr6.yaml"),
            Sha256FileHex(testing::DataPath("scenes/phantom_dual_kr6.yaml")));
}

TEST(LoadScene, ReadsEveryShippedScene) {
  for (const char* name : {"phantom_dual_kr6", "phantom_kr6_ur5", "single_kr6", "three_robots"}) {
    const Scene scene = LoadScene(testing::DataPath(std::string("scenes/") + name + ".yaml"));
    EXPECT_NO_THROW(ValidateScene(scene)) << name;
    EXPECT_GE(scene.trajectories.size(), 8u) << name;
  }
  EXPECT_EQ(LoadScene(testing::DataPath("scenes/three_robots.yaml")).robots.size(), 3u);
  EXPECT_EQ(LoadScene(testing::DataPath("scenes/single_kr6.yaml")).robots.size(), 1u);
}

TEST(LoadScene, ReadsTheOptionalKeys) {
  const std::string yaml = MinimalScene(
      "    base: {z: 0.5, yaw_deg: -30}\n    start: {x: -0.5, y: 0.2}\n"
      "    posture: {shoulder: front, elbow: up, wrist: flip}\n"
      "    bounds: {x: [-1, 0], y: [-0.5, 0.5]}\n",
      "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n",
      "weights: {k1: 1, k2: 0, k3: 0.5, k_clearance: 2, clearance_margin: 0.01}\n"
      "bounds: {x: [-2, 2], y: [-1, 1]}\n"
      "options: {solver: nelder-mead, starts: 3, seed: 9, roll: per-trajectory, threads: 2,\n"
      "          insertion_samples: 4, max_evaluations: 500}\n"
      "verification: {step: 0.002, joint_margin_deg: 3, max_joint_step_deg: 4,\n"
      "               max_condition_number: 50, clearance_margin: 0.004, robustness_samples: 5,\n"
      "               robustness_translation: 0.001, robustness_rotation_deg: 1}\n"
      "environment:\n"
      "  - {name: frame, cylinder: {radius: 0.12, length: 0.04}, pose: {xyz: [0, 0, 1.0]}}\n"
      "  - {name: pole, capsule: {radius: 0.02, length: 0.5}}\n"
      "allowed_contacts:\n  - [guide/tool, frame]\n  - [guide/link_6, pole]\n");
  const std::string path = testing::MakeTempDir() + "/full.yaml";
  testing::WriteFile(path, yaml);
  const Scene scene = LoadScene(path);
  const SceneRobot& robot = scene.robots[0];
  EXPECT_DOUBLE_EQ(robot.base_z, 0.5);
  EXPECT_NEAR(robot.base_yaw, DegToRad(-30), 1e-15);
  ASSERT_TRUE(robot.start.has_value());
  EXPECT_DOUBLE_EQ(robot.start->x(), -0.5);
  EXPECT_FALSE(robot.posture.automatic);
  EXPECT_TRUE(robot.posture.branch.wrist_flip);
  EXPECT_DOUBLE_EQ(scene.RobotBounds(0).x_max, 0.0);
  EXPECT_DOUBLE_EQ(scene.weights.k1, 1.0);
  EXPECT_DOUBLE_EQ(scene.weights.k_clearance, 2.0);
  EXPECT_DOUBLE_EQ(scene.weights.clearance_margin, 0.01);
  EXPECT_DOUBLE_EQ(scene.bounds.x_min, -2.0);
  EXPECT_EQ(scene.options.solver, SolverKind::kNelderMead);
  EXPECT_EQ(scene.options.starts, 3);
  EXPECT_EQ(scene.options.seed, 9u);
  EXPECT_EQ(scene.options.roll, RollMode::kPerTrajectory);
  EXPECT_EQ(scene.options.threads, 2);
  EXPECT_EQ(scene.options.insertion_samples, 4);
  EXPECT_EQ(scene.options.max_evaluations, 500);
  EXPECT_DOUBLE_EQ(scene.verification.step, 0.002);
  EXPECT_NEAR(scene.verification.joint_margin, DegToRad(3), 1e-15);
  EXPECT_NEAR(scene.verification.max_joint_step, DegToRad(4), 1e-15);
  EXPECT_DOUBLE_EQ(scene.verification.max_condition_number, 50);
  EXPECT_EQ(scene.verification.robustness_samples, 5);
  EXPECT_NEAR(scene.verification.robustness_rotation, DegToRad(1), 1e-15);
  ASSERT_EQ(scene.environment.size(), 2u);
  EXPECT_EQ(scene.environment[0].shape.shape.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(scene.environment[0].shape.X_LS.translation().z(), 1.0);
  EXPECT_EQ(scene.environment[1].shape.shape.kind, ShapeKind::kCapsule);
  EXPECT_EQ(scene.allowed_contacts[1].first, "guide/link_6");
}

TEST(LoadScene, ResolvesPathsRelativeToTheSceneFile) {
  const std::string dir = testing::MakeTempDir();
  std::filesystem::create_directories(dir + "/scenes");
  std::filesystem::copy(testing::SourcePath("data/robots"), dir + "/robots");
  std::filesystem::copy(testing::SourcePath("data/tools"), dir + "/tools");
  std::filesystem::copy_file(testing::DataPath("scenes/single_kr6.yaml"),
                             dir + "/scenes/single_kr6.yaml");
  const Scene scene = LoadScene(dir + "/scenes/single_kr6.yaml");
  EXPECT_EQ(scene.robots[0].urdf_path, dir + "/robots/kuka_kr6r900sixx.urdf");
  EXPECT_EQ(scene.robots[0].tool_path, dir + "/tools/guide_tube.yaml");
}

TEST(LoadScene, NamesTheUnknownKey) {
  const std::string top = ErrorOf(MinimalScene() + "weigths: {k1: 1}\n");
  EXPECT_THAT(top, StartsWith("/"));
  EXPECT_THAT(top, HasSubstr("scene.yaml: weigths: unknown key 'weigths'"));
  EXPECT_THAT(ErrorOf(MinimalScene("    urdff: x\n")),
              HasSubstr("scene.yaml: robots[0].urdff: unknown key 'urdff'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "weights: {k1: 1, k4: 2}\n"),
              HasSubstr("scene.yaml: weights.k4: unknown key 'k4'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "options: {solver: auto, start: 4}\n"),
              HasSubstr("options.start: unknown key 'start'"));
  EXPECT_THAT(ErrorOf(MinimalScene("    base: {z: 0, yaw: 90}\n")),
              HasSubstr("robots[0].base.yaw: unknown key 'yaw'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "verification: {joint_margin: 2}\n"),
              HasSubstr("verification.joint_margin: unknown key"));
}

TEST(LoadScene, NamesTheMissingFileWithItsAbsolutePath) {
  const std::string dir = testing::MakeTempDir();
  const std::string yaml =
      "robots:\n  - {name: a, urdf: ../robots/nothing.urdf, role: guide}\n"
      "trajectories:\n  - {name: T1, entry: [0, 0, 1], target: [0, 0, 0.9]}\n";
  testing::WriteFile(dir + "/s.yaml", yaml);
  try {
    LoadScene(dir + "/s.yaml");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    const std::string expected = dir + "/s.yaml: robots[0].urdf: file not found: " +
                                 (std::filesystem::path(dir).parent_path() / "robots/nothing.urdf")
                                     .lexically_normal()
                                     .string();
    EXPECT_EQ(std::string(e.what()), expected);
  }
  EXPECT_THAT(ErrorOf(MinimalScene() + "environment:\n  - {name: lamp, mesh: {file: lamp.stl}}\n"),
              HasSubstr("environment[0].mesh.file: file not found: "));
  EXPECT_THAT(ErrorOf("robots: []\n"), HasSubstr("missing key 'trajectories'"));
  try {
    LoadScene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scene.yaml: scene file not found");
  }
}

TEST(LoadScene, RejectsNonFiniteAndMistypedValuesQuotingThem) {
  EXPECT_THAT(
      ErrorOf(MinimalScene("", "  - {name: T1, entry: [0, .nan, 0.09], target: [0, 0, 0.03]}\n")),
      HasSubstr("scene.yaml: trajectories[0].entry[1]: not a finite number: '.nan'"));
  EXPECT_THAT(
      ErrorOf(MinimalScene("", "  - {name: T1, entry: [0, 0, 0.09], target: [0, nan, 0.03]}\n")),
      HasSubstr("trajectories[0].target[1]: not a number: 'nan'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "weights: {k1: .inf}\n"),
              HasSubstr("weights.k1: not a finite number: '.inf'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "weights: {k2: -1}\n"),
              HasSubstr("weights.k2: must not be negative, got -1"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "options: {starts: eight}\n"),
              HasSubstr("options.starts: not an integer: 'eight'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "options: {starts: 0}\n"),
              HasSubstr("options.starts: must be in [1, 100000], got 0"));
  EXPECT_THAT(
      ErrorOf(MinimalScene() + "options: {solver: simplex}\n"),
      HasSubstr("options.solver: expected 'auto', 'nelder-mead' or 'ceres', got 'simplex'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "options: {roll: sometimes}\n"),
              HasSubstr("options.roll: expected 'per-robot' or 'per-trajectory'"));
  EXPECT_THAT(ErrorOf(MinimalScene("", "  - {name: T1, entry: [0, 0], target: [0, 0, 0.03]}\n")),
              HasSubstr("trajectories[0].entry: expected a list of 3 numbers, got a list of 2"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "bounds: {x: [1, -1]}\n"),
              HasSubstr("bounds.x: min must be below max, got [1, -1]"));
  EXPECT_THAT(ErrorOf(MinimalScene("    posture: {elbow: sideways}\n")),
              HasSubstr("robots[0].posture.elbow: expected 'up' or 'down', got 'sideways'"));
  EXPECT_THAT(ErrorOf(MinimalScene("    start: {x: 5, y: 0}\n")),
              HasSubstr("robots[0].start: (5, 0) lies outside the allowed floor region"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "trajectories: 3\n"), HasSubstr("duplicate key"));
  EXPECT_THAT(ErrorOf("robots: [\n"), HasSubstr("YAML syntax error"));
}

TEST(LoadScene, RejectsAnEntryEqualToItsTarget) {
  const std::string trajectories =
      "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n"
      "  - {name: T2, entry: [0, 0.01, 0.09], target: [0, 0, 0.03]}\n"
      "  - {name: T3, entry: [0, 0.02, 0.09], target: [0, 0, 0.03]}\n"
      "  - {name: T4, entry: [0.01, 0.02, 0.08], target: [0.01, 0.02, 0.08]}\n";
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectories)),
              HasSubstr("scene.yaml: trajectories[3] (T4): entry equals target"));
}

TEST(LoadScene, RejectsAllZeroWeightsAndDuplicateNames) {
  EXPECT_THAT(ErrorOf(MinimalScene() + "weights: {k1: 0, k2: 0, k3: 0}\n"),
              HasSubstr("scene.yaml: weights: k1, k2, k3 are all zero"));
  EXPECT_THAT(ErrorOf(MinimalScene("",
                                   "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n"
                                   "  - {name: T1, entry: [0, 0, 0.08], target: [0, 0, 0.03]}\n")),
              HasSubstr("trajectories[1] (T1): duplicate trajectory name 'T1'"));
  std::string two = MinimalScene();
  const std::string robot =
      two.substr(two.find("  - name: guide"), two.find("patient:") - two.find("  - name: guide"));
  two.insert(two.find("patient:"), robot);
  EXPECT_THAT(ErrorOf(two), HasSubstr("robots[1].name: duplicate robot name 'guide'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "allowed_contacts:\n  - [guide/link_99, head]\n"),
              HasSubstr("allowed_contacts[0][0]: robot 'guide' has no link 'link_99'"));
  EXPECT_THAT(ErrorOf(MinimalScene() + "allowed_contacts:\n  - [guide/tool, lamp]\n"),
              HasSubstr("allowed_contacts[0][1]: 'lamp' is neither an environment object"));
}

TEST(LoadScene, KeepsTheLoaderErrorAsTheNestedCause) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteFile(dir + "/broken.urdf", "<robot name='x'><link name='a'/></robot>");
  const std::string yaml =
      "robots:\n  - {name: a, urdf: broken.urdf, role: guide}\n"
      "trajectories:\n  - {name: T1, entry: [0, 0, 1], target: [0, 0, 0.9]}\n";
  testing::WriteFile(dir + "/s.yaml", yaml);
  try {
    LoadScene(dir + "/s.yaml");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("s.yaml: robots[0]: cannot load robot 'a'"));
    bool nested = false;
    try {
      std::rethrow_if_nested(e);
    } catch (const std::exception& cause) {
      nested = true;
      EXPECT_THAT(cause.what(), HasSubstr("broken.urdf"));
    }
    EXPECT_TRUE(nested);
  }
}

int LinksWithShapes(const SceneRobot& robot) {
  int count = 0;
  for (const ChainLink& link : robot.robot->links()) count += link.collision.empty() ? 0 : 1;
  return count;
}

TEST(LoadScene, SkipsTheUrdfsCollisionMeshesOnRequestAndKeepsItsPrimitives) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteFile(dir + "/urdf.yaml", MinimalScene("    collision: urdf\n"));
  testing::WriteFile(dir + "/primitives.yaml", MinimalScene("    collision: primitives\n"));
  const Scene with = LoadScene(dir + "/urdf.yaml");
  const Scene without = LoadScene(dir + "/primitives.yaml");
  EXPECT_TRUE(with.robots[0].collision_meshes);
  EXPECT_FALSE(without.robots[0].collision_meshes);
  // The shipped URDF has primitives only: the same shapes either way.
  EXPECT_GT(LinksWithShapes(with.robots[0]), 3);
  EXPECT_EQ(LinksWithShapes(without.robots[0]), LinksWithShapes(with.robots[0]));
  EXPECT_EQ(without.robots[0].robot->tool().geometry.size(),
            with.robots[0].robot->tool().geometry.size());
  // Written back as it was read.
  const std::string yaml = SceneToYaml(without, dir + "/primitives.yaml");
  EXPECT_THAT(yaml, HasSubstr("collision: primitives"));
  EXPECT_FALSE(LoadSceneFromString(yaml, dir + "/primitives.yaml").robots[0].collision_meshes);
  EXPECT_THAT(SceneToYaml(with, dir + "/urdf.yaml"), Not(HasSubstr("collision:")));

  EXPECT_THAT(ErrorOf(MinimalScene("    collision: none\n")),
              HasSubstr("scene.yaml: robots[0].collision: expected 'urdf' (all of its collision "
                        "geometry) or 'primitives' (its meshes skipped), got 'none'"));
}

TEST(LoadScene, ReadsAVendorUrdfWhoseMeshesAreMissingWhenToldToSkipThem) {
  const std::string vendor = testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "../shared/vendor-urdf is absent";
  auto with_urdf = [&](std::string yaml) {
    const std::string kr6 = testing::DataPath("robots/kuka_kr6r900sixx.urdf");
    return yaml.replace(yaml.find(kr6), kr6.size(), vendor + "/no_meshes/irb1200_7_70.urdf");
  };
  EXPECT_THAT(ErrorOf(with_urdf(MinimalScene())), HasSubstr("collision mesh not found"));
  const std::string path = testing::MakeTempDir() + "/abb.yaml";
  testing::WriteFile(path, with_urdf(MinimalScene("    collision: primitives\n")));
  const Scene scene = LoadScene(path);
  EXPECT_EQ(scene.robots[0].robot->name(), "abb_irb1200_7_70");
  EXPECT_EQ(LinksWithShapes(scene.robots[0]), 0);  // Its geometry is all meshes.
  EXPECT_FALSE(scene.robots[0].robot->tool().geometry.empty());
}

TEST(LoadScene, ReadsHowTheClearanceTermSeesMeshes) {
  EXPECT_EQ(LoadSceneFromString(MinimalScene(), "s.yaml").options.clearance_meshes,
            PlanOptions::ClearanceMeshes::kHull);
  const Scene exact = LoadSceneFromString(
      MinimalScene("", "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n",
                   "options: {clearance_meshes: exact}\n"),
      "s.yaml");
  EXPECT_EQ(exact.options.clearance_meshes, PlanOptions::ClearanceMeshes::kExact);
  EXPECT_THAT(SceneToYaml(exact, "s.yaml"), HasSubstr("clearance_meshes: exact"));
  const Scene cover = LoadSceneFromString(
      MinimalScene("", "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n",
                   "options: {clearance_meshes: cover}\n"),
      "s.yaml");
  EXPECT_EQ(cover.options.clearance_meshes, PlanOptions::ClearanceMeshes::kCover);
  EXPECT_THAT(SceneToYaml(cover, "s.yaml"), HasSubstr("clearance_meshes: cover"));
  EXPECT_THAT(
      ErrorOf(MinimalScene("", "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n",
                           "options: {clearance_meshes: triangles}\n")),
      HasSubstr("scene.yaml: options.clearance_meshes: expected 'hull', 'cover' or 'exact', "
                "got 'triangles'"));
}

// The input name of a file outside the scene's folder ends with its file name.
bool HasInputEnding(const Scene& scene, const std::string& file_name, const std::string& sha) {
  for (const auto& [name, checksum] : scene.input_checksums) {
    if (name.size() >= file_name.size() &&
        name.compare(name.size() - file_name.size(), file_name.size(), file_name) == 0) {
      return sha.empty() || checksum == sha;
    }
  }
  return false;
}

TEST(SetRobotTool, ReloadsTheRobotAndKeepsTheInputChecksumsTrue) {
  Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  ASSERT_EQ(scene.input_checksums.count("../tools/drill.yaml"), 1u);
  const std::string dir = testing::MakeTempDir();
  const std::string drill = testing::ReadFile(testing::DataPath("tools/drill.yaml"));
  const std::string copy = dir + "/drill_copy.yaml";
  testing::WriteFile(copy, drill);

  SetRobotTool(&scene, 1, copy);
  EXPECT_EQ(scene.robots[1].tool_path, copy);
  EXPECT_TRUE(HasInputEnding(scene, "/drill_copy.yaml", Sha256Hex(drill)));
  EXPECT_EQ(scene.input_checksums.count("../tools/drill.yaml"), 0u);  // No robot uses it now.
  EXPECT_EQ(scene.input_checksums.count("../tools/guide_tube.yaml"), 1u);
  EXPECT_NEAR(scene.robots[1].robot->tool().X_FT.translation().x(), 0.30, 1e-12);

  // The same path with other content: read again, not taken from the cache.
  std::string longer = drill;
  const std::string tcp = "tcp: {xyz: [0.30, 0, 0.10]";
  ASSERT_NE(longer.find(tcp), std::string::npos);
  longer.replace(longer.find(tcp), tcp.size(), "tcp: {xyz: [0.32, 0, 0.10]");
  testing::WriteFile(copy, longer);
  SetRobotTool(&scene, 1, copy);
  EXPECT_NEAR(scene.robots[1].robot->tool().X_FT.translation().x(), 0.32, 1e-12);
  EXPECT_TRUE(HasInputEnding(scene, "/drill_copy.yaml", Sha256Hex(longer)));

  // A tool another robot still uses stays among the inputs.
  SetRobotTool(&scene, 0, copy);
  SetRobotTool(&scene, 1, "");
  EXPECT_EQ(scene.robots[1].tool_path, "");
  EXPECT_TRUE(HasInputEnding(scene, "/drill_copy.yaml", ""));
  EXPECT_EQ(scene.input_checksums.count("../tools/guide_tube.yaml"), 0u);
  SetRobotTool(&scene, 0, "");
  EXPECT_FALSE(HasInputEnding(scene, "/drill_copy.yaml", ""));
  ValidateScene(scene);
}

TEST(SetRobotTool, RefusesWhenTheUrdfChangedSinceTheSceneWasLoaded) {
  const std::string dir = testing::MakeTempDir();
  const std::string urdf = dir + "/kr6.urdf";
  const std::string text = testing::ReadFile(testing::DataPath("robots/kuka_kr6r900sixx.urdf"));
  testing::WriteFile(urdf, text);
  const std::string scene_path = dir + "/scene.yaml";
  testing::WriteFile(scene_path,
                     "name: one robot\nrobots:\n  - {name: guide, urdf: kr6.urdf, role: guide}\n"
                     "patient:\n  X_WP: {xyz: [0, 0, 1.1], rpy_deg: [0, 0, 0]}\n"
                     "trajectories:\n  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n");
  Scene scene = LoadScene(scene_path);
  testing::WriteFile(urdf, text + "<!-- edited -->\n");
  try {
    SetRobotTool(&scene, 0, testing::DataPath("tools/guide_tube.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("kr6.urdf: changed since the scene was loaded"));
  }
  EXPECT_EQ(scene.robots[0].tool_path, "");  // Unchanged.
}

TEST(LoadScene, ReadsThreadsAsACountOrAuto) {
  const std::string trajectory = "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n";
  // Absent: auto, one worker per hardware thread.
  const Scene by_default = LoadSceneFromString(MinimalScene(), "s.yaml");
  EXPECT_EQ(by_default.options.threads, 0);
  EXPECT_GE(WorkerThreads(by_default.options), 1);
  EXPECT_THAT(SceneToYaml(by_default, "s.yaml"), HasSubstr("threads: auto"));
  const Scene automatic =
      LoadSceneFromString(MinimalScene("", trajectory, "options: {threads: auto}\n"), "s.yaml");
  EXPECT_EQ(automatic.options.threads, 0);
  const Scene three =
      LoadSceneFromString(MinimalScene("", trajectory, "options: {threads: 3}\n"), "s.yaml");
  EXPECT_EQ(WorkerThreads(three.options), 3);
  EXPECT_THAT(SceneToYaml(three, "s.yaml"), HasSubstr("threads: 3"));
  // Written and read again: the same.
  EXPECT_EQ(LoadSceneFromString(SceneToYaml(three, "s.yaml"), "s.yaml").options.threads, 3);
  EXPECT_EQ(LoadSceneFromString(SceneToYaml(automatic, "s.yaml"), "s.yaml").options.threads, 0);
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "options: {threads: many}\n")),
              HasSubstr("scene.yaml: options.threads: not an integer: 'many'"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "options: {threads: 0}\n")),
              HasSubstr("scene.yaml: options.threads: must be in [1, 256], got 0"));
}

TEST(LoadScene, ReadsThePlannersJointMarginAndRefusesOneBelowTheChecks) {
  const std::string trajectory = "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n";
  // Unset: the criteria keep the check's margin.
  EXPECT_FALSE(LoadSceneFromString(MinimalScene(), "s.yaml").options.planning_joint_margin);
  const Scene scene = LoadSceneFromString(
      MinimalScene("", trajectory, "options: {planning_joint_margin_deg: 3.5}\n"), "s.yaml");
  ASSERT_TRUE(scene.options.planning_joint_margin.has_value());
  EXPECT_NEAR(*scene.options.planning_joint_margin, DegToRad(3.5), 1e-15);
  const Scene back = LoadSceneFromString(SceneToYaml(scene, "s.yaml"), "s.yaml");
  ASSERT_TRUE(back.options.planning_joint_margin.has_value());
  EXPECT_NEAR(*back.options.planning_joint_margin, DegToRad(3.5), 1e-14);
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory,
                                   "options: {planning_joint_margin_deg: 1.5}\n"
                                   "verification: {joint_margin_deg: 2}\n")),
              HasSubstr("scene.yaml: options.planning_joint_margin_deg: must be at least "
                        "verification.joint_margin_deg (2), got 1.5"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "options: {planning_joint_margin_deg: -1}\n")),
              HasSubstr("options.planning_joint_margin_deg"));
}

TEST(SceneToYaml, WritesASceneThatLoadsBackTheSame) {
  const Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  const std::string path = testing::DataPath("scenes/copy_of_default.yaml");  // never written
  const std::string yaml = SceneToYaml(scene, path);
  EXPECT_THAT(yaml, HasSubstr("../robots/kuka_kr6r900sixx.urdf"));
  const Scene back = LoadSceneFromString(yaml, path);
  EXPECT_EQ(back.name, scene.name);
  ASSERT_EQ(back.robots.size(), scene.robots.size());
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    EXPECT_EQ(back.robots[r].urdf_path, scene.robots[r].urdf_path);
    EXPECT_EQ(back.robots[r].tool_path, scene.robots[r].tool_path);
    EXPECT_EQ(back.robots[r].role, scene.robots[r].role);
    EXPECT_NEAR(back.robots[r].base_yaw, scene.robots[r].base_yaw, 1e-14);
    EXPECT_EQ(back.robots[r].bounds.has_value(), scene.robots[r].bounds.has_value());
  }
  ASSERT_EQ(back.trajectories.size(), scene.trajectories.size());
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    EXPECT_EQ(back.trajectories[i].name, scene.trajectories[i].name);
    EXPECT_EQ(back.trajectories[i].p_PE, scene.trajectories[i].p_PE);
    EXPECT_EQ(back.trajectories[i].p_PG, scene.trajectories[i].p_PG);
  }
  EXPECT_NEAR((back.X_WP.matrix() - scene.X_WP.matrix()).norm(), 0.0, 1e-14);
  EXPECT_EQ(back.weights.k2, scene.weights.k2);
  EXPECT_EQ(back.options.starts, scene.options.starts);
  ASSERT_TRUE(scene.options.planning_joint_margin.has_value());
  ASSERT_TRUE(back.options.planning_joint_margin.has_value());
  EXPECT_NEAR(*back.options.planning_joint_margin, *scene.options.planning_joint_margin, 1e-14);
  EXPECT_EQ(back.environment.size(), scene.environment.size());
  EXPECT_EQ(back.allowed_contacts, scene.allowed_contacts);
}

TEST(EnumNames, AreTheSceneKeywords) {
  EXPECT_STREQ(ToString(RobotRole::kGuide), "guide");
  EXPECT_STREQ(ToString(RobotRole::kInsert), "insert");
  EXPECT_STREQ(ToString(SolverKind::kNelderMead), "nelder-mead");
  EXPECT_STREQ(ToString(SolverKind::kCeres), "ceres");
  EXPECT_STREQ(ToString(SolverKind::kAuto), "auto");
  EXPECT_STREQ(ToString(RollMode::kPerTrajectory), "per-trajectory");
}

TEST(LoadScene, ReadsTheLandmarkAndWritesItBack) {
  const std::string trajectory = "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n";
  EXPECT_FALSE(LoadSceneFromString(MinimalScene(), "s.yaml").landmark);
  const Scene scene = LoadSceneFromString(
      MinimalScene("", trajectory, "landmark: {name: head end of the table, xy: [0.11, -0.02]}\n"),
      "s.yaml");
  ASSERT_TRUE(scene.landmark.has_value());
  EXPECT_EQ(scene.landmark->name, "head end of the table");
  EXPECT_EQ(scene.landmark->p_W, Vector2(0.11, -0.02));
  const Scene back = LoadSceneFromString(SceneToYaml(scene, "s.yaml"), "s.yaml");
  ASSERT_TRUE(back.landmark.has_value());
  EXPECT_EQ(back.landmark->name, scene.landmark->name);
  EXPECT_EQ(back.landmark->p_W, scene.landmark->p_W);
}

TEST(LoadScene, NamesTheBadLandmarkKeyAndValue) {
  const std::string trajectory = "  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n";
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "landmark: {xy: [0, 0]}\n")),
              HasSubstr("scene.yaml: landmark: missing key 'name'"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "landmark: {name: table end}\n")),
              HasSubstr("scene.yaml: landmark: missing key 'xy'"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "landmark: {name: end, xy: [0, 0, 0]}\n")),
              HasSubstr("scene.yaml: landmark.xy: expected [x, y] (m), got a list of 3"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "landmark: {name: end, xy: [0, .nan]}\n")),
              HasSubstr("scene.yaml: landmark.xy[1]"));
  EXPECT_THAT(ErrorOf(MinimalScene("", trajectory, "landmark: {name: end, xy: [0, 0], z: 1}\n")),
              HasSubstr("landmark"));
}

}  // namespace
}  // namespace roboplace::planner
