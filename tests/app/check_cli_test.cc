// `roboplace plan`, `evaluate`, `check` and `report` through the binary. `check` and `report` on a
// plan whose scene files changed after planning:
// check names the changed files and still checks (exit 1 only with --same-inputs); report
// refuses (exit 2, no file) unless --allow-changed-inputs, and then warns in the page.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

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
using ::testing::Not;

class CheckAndReportOverChangedInputs : public ::testing::Test {
 protected:
  // A copy of data/ (scene, robots, tools) and a plan of its single-robot scene.
  void SetUp() override {
    fs::copy(SourcePath("data"), dir_ + "/data", fs::copy_options::recursive);
    const auto plan = RunRoboplace("plan '" + scene_ + "' -o '" + plan_ + "'");
    ASSERT_EQ(plan.exit_code, 0) << plan.err;
  }
  std::string dir_ = MakeTempDir();
  std::string scene_ = dir_ + "/data/scenes/single_kr6.yaml";
  std::string tool_ = dir_ + "/data/tools/guide_tube.yaml";
  std::string plan_ = dir_ + "/plan.json";
};

// The UR5's base and upper arm, 10 mm apart at every joint position, are named in the summary
// and in the plan as counted below that distance only; check reads the plan back and passes.
TEST(PlanCli, NamesThePairsTheArmsBuildKeepsWithinTheClearanceMargin) {
  const std::string dir = MakeTempDir();
  const std::string scene = SourcePath("data/scenes/phantom_kr6_ur5.yaml");
  const auto plan = RunRoboplace("plan '" + scene + "' -o '" + dir + "/plan.json'");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_THAT(plan.out, HasSubstr("clearance  instrument/base_link - instrument/upper_arm_link "
                                  "counted below 7.5"));
  const nlohmann::json limits =
      nlohmann::json::parse(ReadFile(dir + "/plan.json")).at("cost").at("clearance_limits");
  ASSERT_EQ(limits.size(), 1u);
  EXPECT_EQ(limits[0].at("body_a"), "instrument/base_link");
  EXPECT_NEAR(limits[0].at("distance").get<double>(), 0.0075, 1e-4);
  const auto check = RunRoboplace("check '" + scene + "' '" + dir + "/plan.json'");
  EXPECT_EQ(check.exit_code, 0) << check.err;
}

// --threads takes a count or auto, and the plan is the same whatever it is.
TEST(PlanCli, ThreadsTakesACountOrAutoAndDoesNotChangeThePlan) {
  const std::string scene = SourcePath("data/scenes/single_kr6.yaml");
  auto plan_with = [&](const std::string& threads) {
    const auto run = RunRoboplace("plan '" + scene + "' --starts 2 --json --threads " + threads);
    EXPECT_EQ(run.exit_code, 0) << threads << ": " << run.err;
    nlohmann::json j = nlohmann::json::parse(run.out);
    j.erase("timing");
    return j.dump();
  };
  const std::string one = plan_with("1");
  EXPECT_EQ(plan_with("auto"), one);
  EXPECT_EQ(plan_with("3"), one);
  for (const char* bad : {"0", "257", "fast", "2x", "-1"}) {
    const auto run = RunRoboplace("plan '" + scene + "' --threads " + bad);
    EXPECT_EQ(run.exit_code, 2) << bad;
    EXPECT_THAT(run.err, HasSubstr("--threads: expected 1 .. 256 or auto")) << bad;
    EXPECT_EQ(run.out, "") << bad;
  }
}

// The clearance demo planned with the J5 separation alone (k_clearance 0) collides on every
// trajectory; the reason says that the clearance term was off and how to turn it on.
TEST(PlanCli, AFailedCollisionCheckSaysWhenTheSceneDoesNotWeightClearance) {
  const std::string dir = MakeTempDir();
  fs::copy(SourcePath("data"), dir + "/data", fs::copy_options::recursive);
  const std::string scene = dir + "/data/scenes/clearance_demo.yaml";
  std::string text = ReadFile(scene);
  const std::string weighted = "k_clearance: 1.0,";
  ASSERT_NE(text.find(weighted), std::string::npos);
  text.replace(text.find(weighted), weighted.size(), "k_clearance: 0,");
  WriteFile(scene, text);
  const auto plan = RunRoboplace("plan '" + scene + "' --json");
  EXPECT_EQ(plan.exit_code, 1) << plan.err;
  const nlohmann::json json = nlohmann::json::parse(plan.out);
  EXPECT_EQ(json.at("status"), "infeasible");
  const std::string reason = json.at("reason");
  EXPECT_THAT(reason, HasSubstr("verification failed: trajectory "));
  EXPECT_THAT(reason,
              HasSubstr("the scene turns the clearance term off (weights.k_clearance is 0"));

  // With the term on, the same scene plans clear and says nothing of it.
  const auto clear = RunRoboplace("plan '" + SourcePath("data/scenes/clearance_demo.yaml") + "'");
  EXPECT_EQ(clear.exit_code, 0) << clear.err;
  EXPECT_THAT(clear.out, Not(HasSubstr("does not weight clearance")));
}

// `evaluate` checks a placement as `plan` checks its plan: the paper's single-search plan of its
// problem collides, and its own placement evaluated says so (exit 1, the same verification);
// --no-verify gives Q and the poses only (exit 0: every pose is reachable).
TEST(EvaluateCli, VerifiesThePlacementAsPlanDoesUnlessToldNotTo) {
  const std::string scene = SourcePath("data/scenes/paper_ronna.yaml");
  const auto plan = RunRoboplace("plan '" + scene + "' --solver nelder-mead --starts 1 --json");
  ASSERT_EQ(plan.exit_code, 1) << plan.err;
  const nlohmann::json planned = nlohmann::json::parse(plan.out);
  ASSERT_TRUE(planned.contains("verification"));
  std::string xy, rolls;
  for (const nlohmann::json& robot : planned.at("robots")) {
    xy += robot.at("X_WB").at("xyz")[0].dump() + "," + robot.at("X_WB").at("xyz")[1].dump() + ",";
    rolls += robot.at("roll_deg").dump() + ",";
  }
  const std::string placement = xy + rolls.substr(0, rolls.size() - 1);
  const std::string evaluate = "evaluate '" + scene + "' --placement=" + placement;

  const auto verified = RunRoboplace(evaluate + " --json");
  EXPECT_EQ(verified.exit_code, 1) << verified.err;
  const nlohmann::json j = nlohmann::json::parse(verified.out);
  EXPECT_EQ(j.at("status"), "infeasible");
  EXPECT_THAT(j.at("reason").get<std::string>(), HasSubstr("verification failed: trajectory "));
  ASSERT_TRUE(j.contains("verification"));
  EXPECT_EQ(j.at("verification").at("execution_rate"),
            planned.at("verification").at("execution_rate"));
  EXPECT_EQ(j.at("verification").at("min_clearance"),
            planned.at("verification").at("min_clearance"));
  const auto text = RunRoboplace(evaluate);
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_THAT(text.out, HasSubstr("execution rate "));
  EXPECT_THAT(text.out, HasSubstr("FAIL"));

  const auto cheap = RunRoboplace(evaluate + " --no-verify --json");
  EXPECT_EQ(cheap.exit_code, 0) << cheap.err;
  const nlohmann::json unverified = nlohmann::json::parse(cheap.out);
  EXPECT_EQ(unverified.at("status"), "feasible");
  EXPECT_FALSE(unverified.contains("verification"));
  EXPECT_EQ(unverified.at("cost").at("Q"), j.at("cost").at("Q"));
  EXPECT_THAT(RunRoboplace(evaluate + " --no-verify").out, HasSubstr("execution  not verified"));
}

TEST_F(CheckAndReportOverChangedInputs, NoneWhenThePlanIsCheckedAgainstItsOwnFiles) {
  const auto check = RunRoboplace("check '" + scene_ + "' '" + plan_ + "' --same-inputs");
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_THAT(check.out, Not(HasSubstr("inputs:")));
  const auto json = RunRoboplace("check '" + scene_ + "' '" + plan_ + "' --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json inputs = nlohmann::json::parse(json.out).at("inputs");
  EXPECT_TRUE(inputs.at("unchanged").get<bool>());
  EXPECT_TRUE(inputs.at("changes").empty());
}

TEST_F(CheckAndReportOverChangedInputs, CheckNamesTheEditedToolAndStillChecks) {
  WriteFile(tool_, ReadFile(tool_) + "# edited after planning\n");
  const auto check = RunRoboplace("check '" + scene_ + "' '" + plan_ + "'");
  EXPECT_EQ(check.exit_code, 0) << check.err;  // A comment: the plan still executes.
  EXPECT_THAT(check.out, HasSubstr("inputs: 1 file(s) differ from those the plan was made from"));
  EXPECT_THAT(check.out, HasSubstr("../tools/guide_tube.yaml: "));
  EXPECT_THAT(check.out, HasSubstr("when planned"));
  EXPECT_THAT(check.out, HasSubstr("T1        pass"));

  const auto strict = RunRoboplace("check '" + scene_ + "' '" + plan_ + "' --same-inputs");
  EXPECT_EQ(strict.exit_code, 1);

  const auto json = RunRoboplace("check '" + scene_ + "' '" + plan_ + "' --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json inputs = nlohmann::json::parse(json.out).at("inputs");
  EXPECT_FALSE(inputs.at("unchanged").get<bool>());
  ASSERT_EQ(inputs.at("changes").size(), 1u);
  EXPECT_EQ(inputs["changes"][0].at("path"), "../tools/guide_tube.yaml");
  EXPECT_EQ(inputs["changes"][0].at("now").get<std::string>().size(), 64u);
  EXPECT_NE(inputs["changes"][0].at("now"), inputs["changes"][0].at("planned"));
}

TEST_F(CheckAndReportOverChangedInputs, ReportRefusesUnlessAllowedAndThenWarns) {
  WriteFile(scene_, ReadFile(scene_) + "# edited after planning\n");
  const std::string html = dir_ + "/report.html";
  const auto refused =
      RunRoboplace("report '" + plan_ + "' --scene '" + scene_ + "' -o '" + html + "'");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("plan.json: scene.checksums: 1 input file(s)"));
  EXPECT_THAT(refused.err, HasSubstr("single_kr6.yaml: "));
  EXPECT_THAT(refused.err, HasSubstr("--allow-changed-inputs"));
  EXPECT_FALSE(fs::exists(html));

  const auto allowed = RunRoboplace("report '" + plan_ + "' --scene '" + scene_ + "' -o '" + html +
                                    "' --allow-changed-inputs");
  ASSERT_EQ(allowed.exit_code, 0) << allowed.err;
  const std::string page = ReadFile(html);
  EXPECT_THAT(page, HasSubstr("Inputs changed since planning"));
  EXPECT_THAT(page, HasSubstr("Changed since planning"));
  EXPECT_THAT(page, HasSubstr("single_kr6.yaml"));
}

}  // namespace
}  // namespace roboplace::app
