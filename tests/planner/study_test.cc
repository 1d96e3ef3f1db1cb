#include "roboplace/planner/study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "roboplace/planner/verify.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;

template <typename E, typename F>
std::string MessageOf(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// Two robots, two trajectories, a head holder that can be carried; planned quickly.
Scene SmallScene() {
  const std::string yaml = R"(
name: study-test
robots:
  - name: guide
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/guide_tube.yaml
    role: guide
    base: {z: 0.8}
    bounds: {x: [-1.2, -0.2], y: [-1.0, 1.0]}
  - name: insert
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/drill.yaml
    role: insert
    base: {z: 0.8, yaw_deg: 180}
    bounds: {x: [0.2, 1.2], y: [-1.0, 1.0]}
patient:
  X_WP: {xyz: [0, 0, 1.1], rpy_deg: [0, 0, 0]}
trajectories:
  - {name: T1, entry: [0.0, 0.0, 0.09], target: [0.0, 0.0, 0.03]}
  - {name: T2, entry: [0.05, 0.03, 0.075], target: [0.01, 0.01, 0.02]}
environment:
  - {name: holder, box: {size: [0.05, 0.05, 0.05]}, pose: {xyz: [0, 0.3, 1.0], rpy_deg: [0, 0, 0]}}
  - {name: floor_box, box: {size: [0.1, 0.1, 0.1]}, pose: {xyz: [0, 1.4, 0.05], rpy_deg: [0, 0, 0]}}
options: {starts: 1, max_evaluations: 150, seed: 3}
verification: {step: 0.005}
allowed_contacts:
  - [guide/tool, insert/tool]
)";
  return LoadSceneFromString(yaml, roboplace::testing::DataPath("scenes/study_test.yaml"));
}

MonteCarloRow MakeRow(int id, int executed, const std::string& failures) {
  MonteCarloRow row;
  row.id = id;
  row.height = 0.01 * id;
  row.roll_deg = 1.5;
  row.pitch_deg = -2.0 / 3.0;
  row.yaw_deg = 20.0;
  row.feasible = failures != "plan infeasible:1";
  row.Q = 1.0 + id;
  row.trajectories = 4;
  row.executed = executed;
  row.collisions = failures.find("collision:1") != std::string::npos ? 1 : 0;
  row.min_clearance = row.feasible ? 0.01 * (id + 1) : std::numeric_limits<double>::quiet_NaN();
  row.min_j5_distance = 0.3;
  row.worst_condition_number = 7.5;
  row.failures = failures;
  row.reason = row.feasible ? "" : "T2: insert: no IK solution, \"far\"";
  row.x = {-0.6, 0.6};
  row.y = {0.0, 0.1};
  row.plan_seconds = 1.0 + id;
  row.verify_seconds = 0.5;
  return row;
}

TEST(MonteCarloPoses, AreAFunctionOfSeedAndIdOnlyAndStayInTheirRanges) {
  MonteCarloOptions options;
  options.seed = 7;
  options.samples = 10;
  MonteCarloOptions more = options;
  more.samples = 1000;
  for (int id = 0; id < 10; ++id) {
    const PatientOffset a = SamplePatientOffset(options, id);
    const PatientOffset b = SamplePatientOffset(more, id);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.yaw, b.yaw);
    EXPECT_GE(a.height, -0.1);
    EXPECT_LE(a.height, 0.1);
    EXPECT_LE(std::abs(a.yaw), DegToRad(30.0));
    EXPECT_LE(std::abs(a.roll), DegToRad(10.0));
    EXPECT_LE(std::abs(a.pitch), DegToRad(10.0));
  }
  EXPECT_NE(SamplePatientOffset(options, 0).height, SamplePatientOffset(options, 1).height);
  MonteCarloOptions other = options;
  other.seed = 8;
  EXPECT_NE(SamplePatientOffset(options, 3).yaw, SamplePatientOffset(other, 3).yaw);
  // A fixed range gives its value.
  other.height_min = other.height_max = 0.05;
  EXPECT_EQ(SamplePatientOffset(other, 4).height, 0.05);
}

TEST(MonteCarloPoses, MovePatientLiftsAndTurnsThePatientAndCarriesOnlyListedObjects) {
  const Scene scene = SmallScene();
  const PatientOffset offset{0.05, 0.0, 0.0, DegToRad(90.0)};
  const Scene moved = MovePatient(scene, offset, {"holder"});
  EXPECT_TRUE(moved.X_WP.translation().isApprox(Vector3(0, 0, 1.15)));
  // P's x axis now points along W's y.
  EXPECT_TRUE((moved.X_WP.linear() * Vector3::UnitX()).isApprox(Vector3::UnitY()));
  // An entry point moves with P.
  const Vector3 p_PE = scene.trajectories[1].p_PE;
  EXPECT_TRUE((moved.X_WP * p_PE).isApprox(Vector3(-0.03, 0.05, 1.225), 1e-12));
  // The holder keeps its pose in P: (0, 0.3, -0.1) in P becomes (-0.3, 0, 1.05) in W.
  EXPECT_TRUE(moved.environment[0].shape.X_LS.translation().isApprox(Vector3(-0.3, 0, 1.05)));
  EXPECT_TRUE(moved.environment[1].shape.X_LS.translation().isApprox(Vector3(0, 1.4, 0.05)));
}

TEST(MonteCarloPoses, ObjectsContainingThePatientOriginAreCarriedByDefault) {
  Scene scene = SmallScene();
  EXPECT_TRUE(ObjectsAtPatientOrigin(scene).empty());
  EnvironmentObject head;
  head.name = "head";
  head.shape.shape.kind = ShapeKind::kSphere;
  head.shape.shape.radius = 0.09;
  head.shape.X_LS.translation() = Vector3(0.02, 0.0, 1.1);
  scene.environment.push_back(head);
  EnvironmentObject frame = head;
  frame.name = "frame";
  frame.shape.shape.kind = ShapeKind::kBox;
  frame.shape.shape.size = Vector3(0.3, 0.3, 0.02);
  frame.shape.X_LS.translation() = Vector3(0.0, 0.0, 1.0);  // 9 cm below: not around P
  scene.environment.push_back(frame);
  EXPECT_EQ(ObjectsAtPatientOrigin(scene), (std::vector<std::string>{"head"}));
}

TEST(MonteCarloOptions, BadRangesAndUnknownObjectsAreRejected) {
  const Scene scene = SmallScene();
  MonteCarloOptions o;
  o.samples = 0;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { o.Validate(); }),
            "--samples must be >= 1, got 0");
  o = {};
  o.height_min = 0.2;
  o.height_max = 0.1;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { o.Validate(); }),
            "--height-range: expected MIN:MAX with MIN <= MAX, got 0.2:0.1");
  o = {};
  o.yaw_max = DegToRad(200.0);
  EXPECT_THAT(MessageOf<std::invalid_argument>([&] { o.Validate(); }),
              HasSubstr("--yaw-range: must lie within +-180"));
  o = {};
  o.carried = {"head"};
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { o.Validate(&scene); }),
            "--carry: the scene has no environment object 'head' (it has: holder, floor_box)");
}

TEST(MonteCarloSummary, CountsExecutionCollisionsFailuresAndTimes) {
  const std::vector<MonteCarloRow> rows = {MakeRow(0, 4, ""), MakeRow(1, 3, "collision:1"),
                                           MakeRow(2, 2, "joint limit:1;unreachable:1"),
                                           MakeRow(3, 0, "plan infeasible:1")};
  const MonteCarloSummary s = SummarizeMonteCarlo(rows);
  EXPECT_EQ(s.samples, 4);
  EXPECT_EQ(s.feasible, 3);
  EXPECT_EQ(s.fully_executed, 1);
  EXPECT_EQ(s.trajectories, 16);
  EXPECT_EQ(s.executed, 9);
  EXPECT_DOUBLE_EQ(s.execution_rate, 9.0 / 16.0);
  EXPECT_EQ(s.collisions, 1);
  EXPECT_EQ(s.failures,
            (std::map<std::string, int>{
                {"collision", 1}, {"joint limit", 1}, {"plan infeasible", 1}, {"unreachable", 1}}));
  EXPECT_DOUBLE_EQ(s.min_clearance, 0.01);
  EXPECT_DOUBLE_EQ(s.plan_time.total, 1 + 2 + 3 + 4);
  EXPECT_DOUBLE_EQ(s.plan_time.median, 2.5);
  EXPECT_DOUBLE_EQ(s.plan_time.max, 4.0);
  EXPECT_DOUBLE_EQ(s.sample_time.mean, 3.0);
  const nlohmann::json j = MonteCarloSummaryToJson(s);
  EXPECT_EQ(j["failures"]["plan infeasible"], 1);
  EXPECT_EQ(j["execution_rate"], 9.0 / 16.0);
}

TEST(MonteCarloFiles, CsvAndJsonReadBackExactly) {
  const Scene scene = SmallScene();
  MonteCarloOptions options;
  options.samples = 4;
  const std::vector<MonteCarloRow> rows = {MakeRow(0, 4, ""), MakeRow(1, 3, "collision:1"),
                                           MakeRow(3, 0, "plan infeasible:1")};
  const std::string csv = MonteCarloToCsv(2, rows);
  int robots = 0;
  const std::vector<MonteCarloRow> back = MonteCarloFromCsv(csv, "mc.csv", &robots);
  EXPECT_EQ(robots, 2);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_TRUE(SameResult(rows[i], back[i])) << i;
  EXPECT_EQ(MonteCarloToCsv(2, back), csv);
  const nlohmann::json j = MonteCarloToJson(scene, options, rows);
  EXPECT_EQ(j["samples"], 4);
  const std::vector<MonteCarloRow> from_json =
      MonteCarloFromJson(nlohmann::json::parse(j.dump(2)), "mc.json");
  ASSERT_EQ(from_json.size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_TRUE(SameResult(rows[i], from_json[i])) << i;
  }
  EXPECT_THAT(MessageOf<std::runtime_error>([] { MonteCarloFromCsv("id,x\n", "bad.csv"); }),
              HasSubstr("bad.csv: missing column 'height_m'"));
}

TEST(MonteCarloResume, KeepsRowsOfTheSameDrawsAndRefusesOthers) {
  MonteCarloOptions options;
  options.samples = 6;
  std::vector<MonteCarloRow> existing;
  for (int id : {1, 4}) {
    MonteCarloRow row = MakeRow(id, 4, "");
    const PatientOffset o = SamplePatientOffset(options, id);
    row.height = o.height;
    row.roll_deg = RadToDeg(o.roll);
    row.pitch_deg = RadToDeg(o.pitch);
    row.yaw_deg = RadToDeg(o.yaw);
    existing.push_back(row);
  }
  const std::vector<MonteCarloRow> kept = MonteCarloRowsToResume(options, existing, "mc.csv");
  EXPECT_EQ(kept.size(), 2u);
  EXPECT_EQ(PendingSamples(options, {1, 1}, kept), (std::vector<int>{0, 2, 3, 5}));
  EXPECT_EQ(PendingSamples(options, {2, 2}, kept), (std::vector<int>{3, 5}));
  MonteCarloOptions other = options;
  other.seed = 99;
  EXPECT_THAT(
      MessageOf<std::runtime_error>([&] { MonteCarloRowsToResume(other, existing, "mc.csv"); }),
      HasSubstr("mc.csv: sample id 1 has another patient pose"));
  other = options;
  other.samples = 3;
  EXPECT_THAT(
      MessageOf<std::runtime_error>([&] { MonteCarloRowsToResume(other, existing, "mc.csv"); }),
      HasSubstr("mc.csv: sample id 4 is outside 0..2"));
}

TEST(MonteCarloRun, SamplesAreIdenticalWhateverTheJobsAndShards) {
  const Scene scene = SmallScene();
  MonteCarloOptions options;
  options.samples = 4;
  const std::vector<MonteCarloRow> one =
      RunMonteCarlo(scene, options, PendingSamples(options, {1, 1}, {}), 1);
  const std::vector<MonteCarloRow> two =
      RunMonteCarlo(scene, options, PendingSamples(options, {1, 1}, {}), 2);
  std::vector<MonteCarloRow> shards;
  for (int i = 1; i <= 2; ++i) {
    for (MonteCarloRow& row :
         RunMonteCarlo(scene, options, PendingSamples(options, {i, 2}, {}), 1)) {
      shards.push_back(row);
    }
  }
  std::sort(shards.begin(), shards.end(),
            [](const MonteCarloRow& a, const MonteCarloRow& b) { return a.id < b.id; });
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  ASSERT_EQ(shards.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(SameResult(one[i], two[i])) << i;
    EXPECT_TRUE(SameResult(one[i], shards[i])) << i;
    EXPECT_EQ(one[i].trajectories, 2);
    EXPECT_LE(one[i].executed, 2);
    EXPECT_EQ(one[i].feasible, one[i].failures != "plan infeasible:1");
  }
  // Carrying an object changes the collision world per sample but not the determinism.
  options.carried = {"holder"};
  const std::vector<MonteCarloRow> carried = RunMonteCarlo(scene, options, {0, 1}, 2);
  ASSERT_EQ(carried.size(), 2u);
  EXPECT_EQ(carried[0].Q, one[0].Q);  // the holder is not in the cost
}

TEST(StudyPlanCheck, CountsExecutedAndCollidingTrajectoriesAndNamesTheFirstFailure) {
  const auto trajectory = [](const std::string& name, bool ok, double clearance,
                             const std::string& a, const std::string& b) {
    TrajectoryCheck t;
    t.name = name;
    t.ok = ok;
    t.failure = ok ? "" : (clearance <= 0.0 ? kFailureCollision : kFailureJointLimit);
    t.detail = ok ? "" : a + " - " + b;
    t.failure_s = 0.25;
    t.min_clearance = {clearance, a, b, 0.25};
    return t;
  };
  PlanResult plan;
  plan.status = PlanStatus::kFeasible;
  VerificationResult v;
  v.trajectories = {trajectory("T1", true, 0.012, "guide/link_2", "guide/link_4"),
                    trajectory("T2", false, 0.0, "guide/link_5", "insert/link_4"),
                    trajectory("T3", false, -0.03, "guide/link_3", "table"),
                    trajectory("T4", false, 0.02, "insert/link_1", "insert/link_3")};
  v.execution_rate = 0.25;
  v.min_clearance = v.trajectories[2].min_clearance;
  plan.verification = v;
  const StudyPlanCheck c = SummarizePlanCheck(plan, 4);
  EXPECT_TRUE(c.feasible);
  EXPECT_FALSE(c.verified);
  EXPECT_EQ(c.trajectories, 4);
  EXPECT_EQ(c.executed, 1);
  EXPECT_EQ(c.collisions, 2);        // T2 touches (0 mm), T3 overlaps
  EXPECT_EQ(c.robot_collisions, 1);  // T2: guide - insert; T3 is the guide in the table
  EXPECT_EQ(c.min_clearance.distance, -0.03);
  EXPECT_EQ(c.min_clearance.body_b, "table");
  EXPECT_EQ(c.first_failure, "T2: collision at s = 0.250: guide/link_5 - insert/link_4");
  const nlohmann::json j = StudyPlanCheckToJson(c);
  EXPECT_EQ(j["executed"], 1);
  EXPECT_EQ(j["robot_collisions"], 1);
  EXPECT_EQ(j["min_clearance"]["body_a"], "guide/link_3");

  // Every trajectory executed: verified. An infeasible plan is not verified and has no clearance.
  for (TrajectoryCheck& t : plan.verification->trajectories) t.ok = true;
  plan.verification->execution_rate = 1.0;
  EXPECT_TRUE(SummarizePlanCheck(plan, 4).verified);
  plan.status = PlanStatus::kInfeasible;
  const StudyPlanCheck infeasible = SummarizePlanCheck(plan, 4);
  EXPECT_FALSE(infeasible.feasible);
  EXPECT_FALSE(infeasible.verified);
  EXPECT_EQ(infeasible.executed, 0);
  EXPECT_TRUE(std::isnan(infeasible.min_clearance.distance));
  EXPECT_TRUE(StudyPlanCheckToJson(infeasible)["min_clearance"]["distance"].is_null());
}

TEST(Fig4, ScalesTheConditionNumberToZeroOneLowerIsBetter) {
  EXPECT_EQ(ScaledConditionNumber(1.0), 0.0);
  EXPECT_EQ(ScaledConditionNumber(2.0), 0.5);
  EXPECT_NEAR(ScaledConditionNumber(1e9), 1.0, 1e-8);
  EXPECT_TRUE(std::isnan(ScaledConditionNumber(0.5)));
}

TEST(Fig4, ComparesPlansWithAndWithoutSeparationOverEnoughTrajectories) {
  const Scene scene = SmallScene();
  Fig4Options options;
  options.min_trajectories = 5;  // 2 trajectories per pose: 3 poses
  options.jobs = 2;
  const Fig4Result r = RunFig4Study(scene, options);
  EXPECT_EQ(r.samples, 3);
  EXPECT_EQ(r.without.k3, 0.0);
  EXPECT_EQ(r.without.k1, scene.weights.k1);
  EXPECT_EQ(r.with.k3, scene.weights.k3);
  EXPECT_LE(r.trajectories.size(), 6u);
  if (r.infeasible_plans == 0) {
    EXPECT_EQ(r.trajectories.size(), 6u);
  }
  ASSERT_EQ(r.deterioration.size(), 2u);
  if (!r.trajectories.empty()) {
    // The means are those of the listed trajectories, and the percentage follows from them.
    double sum = 0.0;
    for (const Fig4Trajectory& t : r.trajectories) sum += ScaledConditionNumber(t.c_with[0]);
    EXPECT_NEAR(r.scaled_with[0], sum / r.trajectories.size(), 1e-12);
    EXPECT_NEAR(r.deterioration[0],
                (r.scaled_with[0] - r.scaled_without[0]) / r.scaled_without[0] * 100.0, 1e-9);
    EXPECT_NEAR(r.mean_deterioration, 0.5 * (r.deterioration[0] + r.deterioration[1]), 1e-9);
  }
  // Every plan is listed and verified when feasible; the Fig. 3 reading sums them per weighting.
  ASSERT_EQ(r.plans.size(), 2u * r.samples);
  int infeasible = 0, executed_with = 0, collisions_without = 0;
  for (std::size_t k = 0; k < r.plans.size(); ++k) {
    const Fig4Plan& p = r.plans[k];
    EXPECT_EQ(p.sample, static_cast<int>(k / 2));
    EXPECT_EQ(p.separation, k % 2 == 1);
    EXPECT_EQ(p.check.trajectories, 2);
    EXPECT_EQ(p.check.verified, p.check.feasible && p.check.executed == 2);
    EXPECT_EQ(std::isnan(p.check.min_clearance.distance), !p.check.feasible);
    infeasible += p.check.feasible ? 0 : 1;
    if (p.separation) executed_with += p.check.executed;
    if (!p.separation) collisions_without += p.check.collisions;
  }
  EXPECT_EQ(infeasible, r.infeasible_plans);
  EXPECT_EQ(r.fig3_without.plans, r.samples);
  EXPECT_EQ(r.fig3_with.plans, r.samples);
  EXPECT_EQ(r.fig3_with.executed, executed_with);
  EXPECT_EQ(r.fig3_without.collisions, collisions_without);
  EXPECT_LE(r.fig3_with.executed, r.fig3_with.trajectories);
  if (!r.trajectories.empty()) {
    EXPECT_EQ(r.fig3_without.mean_j5_distance, r.mean_j5_without[0]);
    EXPECT_LE(r.fig3_with.min_j5_distance, r.fig3_with.mean_j5_distance);
  }
  const nlohmann::json j = Fig4ToJson(r);
  EXPECT_EQ(j["plans"].size(), r.plans.size());
  EXPECT_EQ(j["plans"][1]["separation"], true);
  EXPECT_EQ(j["fig3"]["with"]["executed"], executed_with);
  EXPECT_EQ(j["paper_mean_deterioration_percent"], 35);
  EXPECT_EQ(j["scaling"], "1 - 1/c (0 = isotropic, 1 = singular; lower is better)");
  // The same study twice gives the same numbers (any jobs).
  options.jobs = 1;
  EXPECT_EQ(Fig4ToJson(RunFig4Study(scene, options)).dump(), j.dump());
}

TEST(Fig2, PlansTheThreeIndividualCriteria) {
  const Scene scene = SmallScene();
  const Fig2Result r = RunFig2Study(scene, 2);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_EQ(r.cases[0].weights.k1, 1.0);
  EXPECT_EQ(r.cases[0].weights.k2, 0.0);
  EXPECT_EQ(r.cases[1].weights.k2, 1.0);
  EXPECT_EQ(r.cases[2].weights.k1, scene.weights.k1);
  for (const Fig2Case& c : r.cases) {
    EXPECT_EQ(c.weights.k3, 0.0);
    ASSERT_EQ(c.mean_distance.size(), 2u);
    // Each feasible plan is verified (robustness off), and its check says what the verification
    // found.
    const bool feasible = c.plan.status == PlanStatus::kFeasible;
    EXPECT_EQ(c.plan.verification.has_value(), feasible) << c.label;
    EXPECT_EQ(c.check.feasible, feasible);
    if (feasible) {
      EXPECT_GT(c.mean_distance[0], 0.1);
      EXPECT_LE(c.mean_horizontal_distance[0], c.mean_distance[0]);
      EXPECT_FALSE(c.plan.verification->robustness.has_value());
      int ok = 0;
      for (const TrajectoryCheck& t : c.plan.verification->trajectories) ok += t.ok ? 1 : 0;
      EXPECT_EQ(c.check.executed, ok);
      EXPECT_EQ(c.check.verified, ok == 2);
      EXPECT_EQ(c.check.min_clearance.distance, c.plan.verification->min_clearance.distance);
    }
  }
  const nlohmann::json j = Fig2ToJson(scene, r);
  EXPECT_EQ(j["cases"].size(), 3u);
  EXPECT_EQ(j["cases"][0]["verification"]["executed"], r.cases[0].check.executed);
  EXPECT_EQ(j["cases"][2]["verification"]["trajectories"], 2);
}

TEST(Fig2, MeanBaseToTargetDistanceAveragesTheRobotsToolPoints) {
  const Scene scene = SmallScene();
  PlanResult plan;
  plan.placement.base_xy = {Vector2(-0.5, 0.0), Vector2(0.5, 0.0)};
  plan.placement.roll = {{0.0}, {0.0}};
  plan.trajectories.resize(2);
  PoseRecord entry;
  entry.robot = 1;
  entry.reachable = true;
  entry.s = 0.0;
  PoseRecord target = entry;
  target.s = 1.0;
  plan.trajectories[0].poses = {entry, target};
  // Robot 1's base origin is (0.5, 0, 0.8); T1's entry (0, 0, 1.19), target (0, 0, 1.13).
  const double d_entry = std::hypot(0.5, 0.39), d_target = std::hypot(0.5, 0.33);
  EXPECT_NEAR(MeanBaseToTargetDistance(scene, plan, 1, false), 0.5 * (d_entry + d_target), 1e-12);
  EXPECT_NEAR(MeanBaseToTargetDistance(scene, plan, 1, true), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(MeanBaseToTargetDistance(scene, plan, 0, false)));
}

}  // namespace
}  // namespace roboplace::planner
