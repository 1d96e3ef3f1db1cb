// The plan as JSON: the keys of docs/plan-format.md, a lossless round trip, timings kept apart,
// non-finite numbers written as null and flagged, and precise errors on bad plan files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roboplace/planner/cost.h"
#include "roboplace/planner/plan.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

// The paper's setting on the shipped phantom, robots and tools: one roll per robot (written as a
// number; WritesPerTrajectoryRollsAsLists covers the lists of the shipped scenes), no clearance.
const Scene& PaperScene() {
  static const Scene scene =
      LoadScene(testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"));
  return scene;
}

// A feasible plan of the paper scene: its planned placement (seed 1), rounded, as in
// cost_test.cc's FeasiblePoint().
PlanResult SamplePlan() {
  const Scene& scene = PaperScene();
  const std::vector<double> x = {-0.25, -0.70, -0.19, 0.67, 0.61, 0.79};
  PlanResult plan = EvaluateScenePlacement(scene, Unpack(scene, x.data()));
  plan.solver.name = "auto";
  plan.solver.starts = 8;
  plan.solver.evaluations = 1234;
  plan.solver.seconds = 0.25;
  plan.solver.history = {{1, 1010.5}, {40, 3.1}, {900, plan.cost.Q}};
  return plan;
}

VerificationResult SampleVerification() {
  VerificationResult v;
  TrajectoryCheck t;
  t.name = "T1";
  t.ok = false;
  t.failure = "collision";
  t.detail = "guide/link_6 and instrument/tool";
  t.failure_s = 0.5;
  t.failure_robot = "";
  t.failure_bodies = {"guide/link_6", "instrument/tool"};
  t.samples = 26;
  t.min_clearance = {-0.001, "guide/link_6", "instrument/tool", 0.5};
  t.min_clearance_q = {JointVector::Constant(0.1), JointVector::Constant(-0.2)};
  t.j5_distance = 0.31;
  t.worst_condition_number = 7.5;
  t.min_joint_margin = DegToRad(12.5);
  t.clearance_profile = {{0.0, 0.01}, {0.5, -0.001}, {1.0, 0.02}};
  v.trajectories = {t};
  v.execution_rate = 0.0;
  v.min_clearance = t.min_clearance;
  RobustnessResult r;
  r.samples = 32;
  r.executable_fraction = 0.75;
  r.worst_min_clearance = -0.002;
  r.translation = 0.002;
  r.rotation = DegToRad(2);
  r.worst_failure = "T1: collision";
  v.robustness = r;
  return v;
}

TEST(PlanToJson, WritesTheDocumentedKeys) {
  const Scene& scene = PaperScene();
  const json j = PlanToJson(scene, SamplePlan());
  EXPECT_EQ(j["status"], "feasible");
  EXPECT_EQ(j["reason"], "");
  EXPECT_EQ(j["scene"]["name"], "Phantom A, dual KR6, per-robot roll (test)");
  EXPECT_EQ(j["scene"]["checksums"].size(), 4u);  // The scene, the URDF, the two tools.
  EXPECT_EQ(j["scene"]["checksums"]["dual_kr6_per_robot.yaml"].get<std::string>().size(), 64u);
  EXPECT_DOUBLE_EQ(j["weights"]["k2"].get<double>(), 0.6);
  ASSERT_EQ(j["robots"].size(), 2u);
  const json& guide = j["robots"][0];
  EXPECT_EQ(guide["name"], "guide");
  EXPECT_DOUBLE_EQ(guide["X_WB"]["xyz"][2].get<double>(), 0.8);
  EXPECT_NEAR(guide["X_WB"]["rpy_deg"][2].get<double>(), 90.0, 1e-12);
  EXPECT_NEAR(guide["roll_deg"].get<double>(), RadToDeg(0.61), 1e-12);
  EXPECT_GT(guide["characteristic_length"].get<double>(), 0.0);
  EXPECT_TRUE(j["cost"]["Q"].is_number());
  EXPECT_EQ(j["cost"]["c"].size(), 2u);
  EXPECT_EQ(j["cost"]["phi"].size(), 2u);
  EXPECT_TRUE(j["cost"]["e"].is_number());
  ASSERT_EQ(j["trajectories"].size(), 10u);
  const json& t = j["trajectories"][0];
  EXPECT_EQ(t["name"], "T1");
  EXPECT_TRUE(t["j5_distance"].is_number());
  ASSERT_EQ(t["poses"].size(), 3u);
  EXPECT_EQ(t["poses"][0]["robot"], "guide");
  EXPECT_EQ(t["poses"][0]["point"], "entry");
  EXPECT_EQ(t["poses"][2]["point"], "target");
  EXPECT_EQ(t["poses"][1]["q"].size(), 6u);
  EXPECT_EQ(t["poses"][1]["p_WJ5"].size(), 3u);
  EXPECT_TRUE(t["poses"][1]["branch"].is_string());
  EXPECT_GE(t["poses"][1]["condition_number"].get<double>(), 1.0);
  EXPECT_EQ(j["solver"]["name"], "auto");
  EXPECT_EQ(j["solver"]["starts"], 8);
  EXPECT_EQ(j["solver"]["evaluations"], 1234);
  EXPECT_EQ(j["solver"]["history"].size(), 3u);
  EXPECT_FALSE(j["solver"].contains("seconds"));
  EXPECT_DOUBLE_EQ(j["timing"]["solver_seconds"].get<double>(), 0.25);
  EXPECT_FALSE(j.contains("non_finite"));
  EXPECT_FALSE(j.contains("verification"));
}

TEST(PlanToJson, ReadsBackToTheSameDocument) {
  const Scene& scene = PaperScene();
  PlanResult plan = SamplePlan();
  plan.verification = SampleVerification();
  const json j = PlanToJson(scene, plan);
  const PlanResult back = PlanFromJson(scene, j, "plan.json");
  EXPECT_EQ(PlanToJson(scene, back).dump(2), j.dump(2));
  EXPECT_EQ(back.placement.base_xy[1], plan.placement.base_xy[1]);
  EXPECT_EQ(back.trajectories[4].poses[2].q, plan.trajectories[4].poses[2].q);
  EXPECT_EQ(back.trajectories[4].poses[2].branch, plan.trajectories[4].poses[2].branch);
  ASSERT_TRUE(back.verification.has_value());
  EXPECT_EQ(back.verification->trajectories[0].failure_bodies[1], "instrument/tool");
  EXPECT_NEAR(back.verification->robustness->rotation, DegToRad(2), 1e-15);
  EXPECT_EQ(j["verification"]["all_pass"], false);
  EXPECT_NEAR(j["verification"]["trajectories"][0]["min_joint_margin_deg"].get<double>(), 12.5,
              1e-12);
}

TEST(PlanToJson, WritesNonFiniteNumbersAsNullAndFlagsThem) {
  const Scene& scene = PaperScene();
  PlanResult plan = SamplePlan();
  plan.cost.Q = std::numeric_limits<double>::quiet_NaN();
  plan.trajectories[2].poses[1].condition_number = std::numeric_limits<double>::infinity();
  const json j = PlanToJson(scene, plan);
  EXPECT_TRUE(j["cost"]["Q"].is_null());
  EXPECT_TRUE(j["trajectories"][2]["poses"][1]["condition_number"].is_null());
  ASSERT_TRUE(j.contains("non_finite"));
  EXPECT_EQ(j["non_finite"][0], "cost.Q");
  EXPECT_EQ(j["non_finite"][1], "trajectories[2].poses[1].condition_number");
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
}

TEST(PlanToJson, WritesPerTrajectoryRollsAsLists) {
  Scene scene = PaperScene();
  scene.options.roll = RollMode::kPerTrajectory;
  std::vector<double> x(2 * 2 + 2 * 10, 0.0);
  x[0] = -0.25, x[1] = -0.70, x[2] = -0.19, x[3] = 0.67;
  for (int i = 0; i < 10; ++i) x[4 + i] = 0.61, x[14 + i] = DegToRad(5.2 + i);
  const PlanResult plan = EvaluateScenePlacement(scene, Unpack(scene, x.data()));
  const json j = PlanToJson(scene, plan);
  ASSERT_TRUE(j["robots"][1]["roll_deg"].is_array());
  EXPECT_NEAR(j["robots"][1]["roll_deg"][3].get<double>(), 8.2, 1e-12);
  const PlanResult back = PlanFromJson(scene, j, "plan.json");
  EXPECT_NEAR(back.placement.roll[1][3], DegToRad(8.2), 1e-15);
}

TEST(PlanFromJson, NamesTheBadKey) {
  const Scene& scene = PaperScene();
  const json good = PlanToJson(scene, SamplePlan());
  auto error = [&](const json& j) {
    try {
      PlanFromJson(scene, j, "plan.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  json j = good;
  j["robots"][1]["name"] = "drill";
  EXPECT_EQ(error(j),
            "plan.json: robots[1].name: 'drill' does not match the scene's robot "
            "'instrument'");
  j = good;
  j["robots"][0].erase("roll_deg");
  EXPECT_THAT(error(j), HasSubstr("plan.json: robots[0]: missing key 'roll_deg'"));
  j = good;
  j["trajectories"][0]["poses"][1]["q"][2] = "x";
  EXPECT_THAT(error(j), HasSubstr("trajectories[0].poses[1].q[2]: expected a number"));
  j = good;
  j["status"] = "maybe";
  EXPECT_THAT(error(j), HasSubstr("status: expected 'feasible' or 'infeasible', got 'maybe'"));
  j = good;
  j["robots"].erase(1);
  EXPECT_THAT(
      error(j),
      HasSubstr("the plan has 1 robots, the scene 'Phantom A, dual KR6, per-robot roll (test)' "
                "has 2"));
  EXPECT_THAT(error(json::array()), HasSubstr("expected a JSON object"));
}

TEST(PlanStatus, HasItsJsonName) {
  EXPECT_STREQ(ToString(PlanStatus::kFeasible), "feasible");
  EXPECT_STREQ(ToString(PlanStatus::kInfeasible), "infeasible");
}

TEST(ChangedInputs, IsEmptyForThePlanOfTheSameFiles) {
  const Scene& scene = PaperScene();
  ASSERT_GE(scene.input_checksums.size(), 3u);  // Scene, URDF, tools.
  EXPECT_TRUE(ChangedInputs(scene, PlanToJson(scene, SamplePlan())).empty());
}

TEST(ChangedInputs, NamesEveryFileThatDiffersAppearsOrDisappears) {
  const Scene& scene = PaperScene();
  json plan = PlanToJson(scene, SamplePlan());
  json& sums = plan["scene"]["checksums"];
  const std::string changed = sums.begin().key();
  const std::string kept_sha = sums[changed].get<std::string>();
  sums[changed] = std::string(64, 'a');
  sums["gone.urdf"] = std::string(64, 'b');
  const std::string missing = std::next(sums.begin(), 1).key();
  ASSERT_NE(missing, changed);
  ASSERT_NE(missing, "gone.urdf");
  const std::string missing_sha = sums[missing].get<std::string>();
  sums.erase(missing);

  const std::vector<InputChange> changes = ChangedInputs(scene, plan);
  ASSERT_EQ(changes.size(), 3u);
  // In path order: ../ paths sort before letters, so find each by name.
  auto find = [&](const std::string& path) {
    for (const InputChange& change : changes) {
      if (change.path == path) return change;
    }
    ADD_FAILURE() << path << " not reported";
    return InputChange{};
  };
  EXPECT_EQ(find(changed).planned, std::string(64, 'a'));
  EXPECT_EQ(find(changed).now, kept_sha);
  EXPECT_EQ(find("gone.urdf").now, "");
  EXPECT_EQ(find(missing).planned, "");
  EXPECT_EQ(find(missing).now, missing_sha);
  for (size_t k = 1; k < changes.size(); ++k) EXPECT_LT(changes[k - 1].path, changes[k].path);

  const std::string text = DescribeInputChanges(changes);
  EXPECT_THAT(text, HasSubstr(changed + ": aaaaaaaa... when planned, " + kept_sha.substr(0, 8) +
                              "... now"));
  EXPECT_THAT(text, HasSubstr("gone.urdf: read by the plan's scene, no longer by this one"));
  EXPECT_THAT(text, HasSubstr(missing + ": not recorded in the plan"));
}

TEST(ChangedInputs, APlanWithoutChecksumsRecordsNone) {
  const Scene& scene = PaperScene();
  json plan = PlanToJson(scene, SamplePlan());
  plan.erase("scene");
  EXPECT_EQ(ChangedInputs(scene, plan).size(), scene.input_checksums.size());
  plan["scene"] = {{"checksums", "not an object"}};
  EXPECT_EQ(ChangedInputs(scene, plan).size(), scene.input_checksums.size());
}

}  // namespace
}  // namespace roboplace::planner
