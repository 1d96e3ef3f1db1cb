// `roboplace export` through the binary, and `export` in the REPL: what is written for a plan of
// the single-robot scene, and bad input (no plan, a plan of another scene, changed inputs, no
// output chosen, unwritable paths) refused with exit 2 and no file written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "repl/repl.h"
#include "test_support.h"

namespace roboplace::app {
namespace {
namespace fs = std::filesystem;
using roboplace::testing::MakeTempDir;
using roboplace::testing::ReadFile;
using roboplace::testing::RunRoboplace;
using roboplace::testing::SourcePath;
using roboplace::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A copy of data/ and a plan of its single-robot scene, made once for the suite.
class ExportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(MakeTempDir());
    fs::copy(SourcePath("data"), *dir_ + "/data", fs::copy_options::recursive);
    const auto plan = RunRoboplace("plan '" + Scene() + "' -o '" + Plan() + "'");
    ASSERT_EQ(plan.exit_code, 0) << plan.err;
  }
  static std::string Scene() { return *dir_ + "/data/scenes/single_kr6.yaml"; }
  static std::string Plan() { return *dir_ + "/data/scenes/plan.json"; }  // Beside its scene.
  static std::string* dir_;
  std::string out_ = MakeTempDir();
};
std::string* ExportCli::dir_ = nullptr;

TEST_F(ExportCli, WritesTheCellUrdfTheJointPathsAndTheFloorSheet) {
  const auto run =
      RunRoboplace("export '" + Plan() + "' --urdf '" + out_ + "/cell.urdf' --joints '" + out_ +
                   "/joints' --floor '" + out_ + "/floor.svg' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json written = nlohmann::json::parse(run.out);
  EXPECT_EQ(written.at("urdf"), out_ + "/cell.urdf");
  EXPECT_EQ(written.at("floor"), out_ + "/floor.svg");
  EXPECT_TRUE(written.at("plan_feasible").get<bool>());
  // One JSON per trajectory and one CSV per trajectory and robot.
  EXPECT_EQ(written.at("joints").at("files").size(), 20u);
  EXPECT_EQ(written.at("joints").at("trajectories").size(), 10u);
  for (const nlohmann::json& file : written.at("joints").at("files")) {
    EXPECT_TRUE(fs::exists(file.get<std::string>())) << file;
  }

  const std::string urdf = ReadFile(out_ + "/cell.urdf");
  EXPECT_THAT(urdf, HasSubstr("<link name=\"world\""));
  EXPECT_THAT(urdf, HasSubstr("<joint name=\"world_to_guide\" type=\"fixed\">"));
  EXPECT_THAT(urdf, HasSubstr("<link name=\"guide_tcp\""));
  EXPECT_THAT(urdf, HasSubstr("<link name=\"table\">"));
  const std::string csv = ReadFile(out_ + "/joints/T1_guide.csv");
  EXPECT_THAT(csv, StartsWith("s,guide_"));
  const nlohmann::json path = nlohmann::json::parse(ReadFile(out_ + "/joints/T1.json"));
  EXPECT_EQ(path.at("trajectory"), "T1");
  EXPECT_EQ(path.at("unit"), "rad");
  EXPECT_EQ(path.at("robots")[0].at("joint_names").size(), 6u);
  const std::string sheet = ReadFile(out_ + "/floor.svg");
  EXPECT_THAT(sheet, HasSubstr("width=\"210mm\" height=\"297mm\""));
  EXPECT_THAT(sheet, HasSubstr("measured from: patient frame origin"));

  const auto text = RunRoboplace("export '" + Plan() + "' --urdf '" + out_ + "/again.urdf'");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("cell URDF written to " + out_ + "/again.urdf (1 robots"));
  EXPECT_EQ(ReadFile(out_ + "/again.urdf"), urdf);  // Same plan, same bytes.
}

TEST_F(ExportCli, RefusesAMissingPlan) {
  const auto run = RunRoboplace("export '" + out_ + "/none.json' --scene '" + Scene() +
                                "' --urdf '" + out_ + "/cell.urdf'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr(out_ + "/none.json: file not found or unreadable"));
  EXPECT_FALSE(fs::exists(out_ + "/cell.urdf"));
}

TEST_F(ExportCli, RefusesAPlanOfAnotherScene) {
  const auto run =
      RunRoboplace("export '" + Plan() + "' --scene '" + *dir_ +
                   "/data/scenes/phantom_dual_kr6.yaml' --urdf '" + out_ + "/cell.urdf'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("plan.json: robots: the plan has 1 robots, the scene"));
  EXPECT_FALSE(fs::exists(out_ + "/cell.urdf"));
}

TEST_F(ExportCli, RefusesChangedInputsUnlessAllowed) {
  const std::string dir = MakeTempDir();
  fs::copy(*dir_ + "/data", dir + "/data", fs::copy_options::recursive);
  fs::copy(Plan(), dir + "/plan.json");
  const std::string scene = dir + "/data/scenes/single_kr6.yaml";
  WriteFile(scene, ReadFile(scene) + "# edited after planning\n");
  const std::string args =
      "export '" + dir + "/plan.json' --scene '" + scene + "' --floor '" + out_ + "/floor.svg'";
  const auto refused = RunRoboplace(args);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("plan.json: scene.checksums: 1 input file(s)"));
  EXPECT_THAT(refused.err, HasSubstr("--allow-changed-inputs"));
  EXPECT_FALSE(fs::exists(out_ + "/floor.svg"));
  const auto allowed = RunRoboplace(args + " --allow-changed-inputs");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  EXPECT_THAT(allowed.err, HasSubstr("warning: 1 input file(s) differ"));
  EXPECT_TRUE(fs::exists(out_ + "/floor.svg"));
}

TEST_F(ExportCli, RefusesWithoutAnOutputAndAtUnwritablePaths) {
  const auto nothing = RunRoboplace("export '" + Plan() + "'");
  EXPECT_EQ(nothing.exit_code, 2);
  EXPECT_THAT(nothing.err, HasSubstr("export: nothing to write: give --urdf FILE"));

  const auto no_folder =
      RunRoboplace("export '" + Plan() + "' --urdf '" + out_ + "/missing/cell.urdf'");
  EXPECT_EQ(no_folder.exit_code, 2);
  EXPECT_THAT(no_folder.err, HasSubstr(out_ + "/missing/cell.urdf: cannot write: folder"));

  WriteFile(out_ + "/a_file", "x");
  const auto under_a_file = RunRoboplace("export '" + Plan() + "' --joints '" + out_ +
                                         "/a_file/joints' --floor '" + out_ + "/floor.svg'");
  EXPECT_EQ(under_a_file.exit_code, 2);
  EXPECT_THAT(under_a_file.err, HasSubstr("--joints: " + out_ + "/a_file/joints: cannot create"));
  EXPECT_FALSE(fs::exists(out_ + "/floor.svg"));  // Nothing written when one output fails.

  const auto over_the_scene = RunRoboplace("export '" + Plan() + "' --urdf '" + Scene() + "'");
  EXPECT_EQ(over_the_scene.exit_code, 2);
  EXPECT_THAT(over_the_scene.err, HasSubstr("refusing to overwrite an input file"));
}

// An infeasible plan (the clearance demo with its clearance term off collides) is exported as it
// is, with exit 1 and a warning; the failing trajectory's paths say so.
TEST(ExportCliOfAnInfeasiblePlan, WritesItWarnsAndExitsOne) {
  const std::string dir = MakeTempDir();
  fs::copy(SourcePath("data"), dir + "/data", fs::copy_options::recursive);
  const std::string scene = dir + "/data/scenes/clearance_demo.yaml";
  std::string text = ReadFile(scene);
  const std::string weighted = "k_clearance: 1.0,";
  ASSERT_NE(text.find(weighted), std::string::npos);
  text.replace(text.find(weighted), weighted.size(), "k_clearance: 0,");
  WriteFile(scene, text);
  const std::string plan = dir + "/data/scenes/plan.json";
  ASSERT_EQ(RunRoboplace("plan '" + scene + "' -o '" + plan + "'").exit_code, 1);
  const auto run = RunRoboplace("export '" + plan + "' --joints '" + dir + "/joints' --json");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr("warning: the plan is infeasible (verification failed: "));
  const nlohmann::json written = nlohmann::json::parse(run.out);
  EXPECT_FALSE(written.at("plan_feasible").get<bool>());
  int failed = 0;
  for (const nlohmann::json& trajectory : written.at("joints").at("trajectories")) {
    if (trajectory.at("ok").get<bool>()) continue;
    ++failed;
    const std::string name = trajectory.at("trajectory");
    const nlohmann::json path = nlohmann::json::parse(ReadFile(dir + "/joints/" + name + ".json"));
    EXPECT_FALSE(path.at("ok").get<bool>());
    EXPECT_THAT(path.at("failure").get<std::string>(), HasSubstr("collision"));
  }
  EXPECT_GT(failed, 0);
}

TEST(ReplExport, WritesTheCurrentPlansOutputsAndRefusesAStaleOne) {
  std::ostringstream out, err;
  ReplSession session{Io{&out, &err, false}, ReplOptions{.no_scene = true}};
  const std::string dir = MakeTempDir();
  EXPECT_EQ(session.Execute("export --urdf '" + dir + "/cell.urdf'"), 2);
  EXPECT_THAT(err.str(), HasSubstr("export: no scene loaded"));
  ASSERT_EQ(session.Execute("load '" + SourcePath("data/scenes/single_kr6.yaml") + "'"), 0)
      << err.str();
  EXPECT_EQ(session.Execute("export --urdf '" + dir + "/cell.urdf'"), 2);
  EXPECT_THAT(err.str(), HasSubstr("export: no plan to export; run plan first"));
  ASSERT_EQ(session.Execute("plan"), 0) << err.str();
  ASSERT_EQ(
      session.Execute("export --urdf '" + dir + "/cell.urdf' --floor '" + dir + "/floor.svg'"), 0)
      << err.str();
  EXPECT_THAT(out.str(), HasSubstr("cell URDF written to " + dir + "/cell.urdf"));
  EXPECT_THAT(ReadFile(dir + "/cell.urdf"), HasSubstr("<link name=\"guide_tcp\""));
  EXPECT_THAT(ReadFile(dir + "/floor.svg"), HasSubstr("Plan: repl: plan"));
  ASSERT_EQ(session.Execute("set weights 0.2 0.5 0.3"), 0) << err.str();
  EXPECT_EQ(session.Execute("export --floor '" + dir + "/stale.svg'"), 2);
  EXPECT_THAT(err.str(), HasSubstr("export: the plan is stale"));
  EXPECT_FALSE(fs::exists(dir + "/stale.svg"));
}

}  // namespace
}  // namespace roboplace::app
