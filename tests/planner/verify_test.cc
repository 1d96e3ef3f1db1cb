#include "roboplace/planner/verify.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;

// data/scenes/clearance_demo.yaml: the head phantom, two KR6 and trajectories T4, T6, T10.
const Scene& DemoScene() {
  static const Scene scene = [] {
    Scene loaded = LoadScene(roboplace::testing::DataPath("scenes/clearance_demo.yaml"));
    loaded.verification.robustness_samples = 0;
    return loaded;
  }();
  return scene;
}

// Where the planner puts the robots with the clearance term on (the scene as shipped): every
// link >= 15 mm clear. Planned once per test binary; ClearanceDemo checks what it verifies to.
Placement CleanPlacement() {
  static const Placement placement = Plan(DemoScene()).placement;
  return placement;
}

// Where it puts them on the J5 separation alone (k_clearance = 0): on T10 the drill runs through
// the guide's upper arm.
Placement CollidingPlacement() {
  static const Placement placement = [] {
    Scene j5_only = DemoScene();
    j5_only.weights.k_clearance = 0.0;
    return Plan(j5_only).placement;
  }();
  return placement;
}

// A trajectory check that failed on a collision between a guide link and an instrument link.
bool CollidesBetweenRobots(const TrajectoryCheck& c) {
  return c.failure == kFailureCollision && c.failure_bodies.size() == 2 &&
         c.failure_bodies[0].substr(0, 6) == "guide/" &&
         c.failure_bodies[1].substr(0, 11) == "instrument/";
}

// The smallest distance over the checked pairs of a fresh world at the given configurations.
ClearanceRecord BruteForceClearance(const Scene& scene, const Placement& placement,
                                    const std::vector<JointVector>& q) {
  CollisionWorld world(scene);
  for (int r = 0; r < static_cast<int>(q.size()); ++r) {
    world.SetConfiguration(r, BasePose(scene, placement, r), q[r]);
  }
  ClearanceRecord best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : world.CheckedPairs()) {
    const double d = world.Distance(a, b);
    if (d < best.distance) best = ClearanceRecord{d, a, b, 0.0};
  }
  return best;
}

// A scene with the default scene's instrument robot alone (no environment), at base (0, 0.5)
// facing -y, in posture front/up/noflip, and one trajectory given in its base frame B
// (X_WP = identity).
struct SingleRobotCase {
  Scene scene;
  Placement placement;
  Isometry3 X_WB;
};

SingleRobotCase InstrumentAlone() {
  SingleRobotCase c;
  c.scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  c.scene.robots = {c.scene.robots[1]};
  c.scene.environment.clear();
  c.scene.allowed_contacts.clear();
  c.scene.X_WP = Isometry3::Identity();
  c.scene.verification.robustness_samples = 0;
  // One posture throughout: the cost would otherwise pick the branch that avoids the trouble.
  c.scene.robots[0].posture.automatic = false;
  c.scene.robots[0].posture.branch = ParseIkBranch("front/up/noflip");
  c.placement.base_xy = {Vector2(0.0, 0.5)};
  c.placement.roll = {{0.0}};
  c.X_WB = BasePose(c.scene, c.placement, 0);
  return c;
}

void SetTrajectory(SingleRobotCase* c, const Vector3& p_BE, const Vector3& p_BG) {
  c->scene.trajectories = {Trajectory{"line", c->X_WB * p_BE, c->X_WB * p_BG}};
}

// The tool roll (placement.h's ToolPose convention) that gives the TCP the orientation of X_BT
// about its own z axis, the trajectory axis. With the tools mounted across the flange the roll
// turns the flange axis, so a test that needs a given wrist configuration must set it.
double RollOf(const SingleRobotCase& c, const Isometry3& X_BT) {
  const Isometry3 X_WT = c.X_WB * X_BT;
  const Isometry3 X_WT0 =
      ToolPose(X_WT.translation(), X_WT.linear().col(2), c.X_WB.translation(), 0.0);
  const Vector3 x_W = X_WT.linear().col(0);
  return std::atan2(x_W.dot(X_WT0.linear().col(1)), x_W.dot(X_WT0.linear().col(0)));
}

// --- Passing and failing plans. ----------------------------------------------------------------

TEST(VerifyPlan, PassesACleanPlanWithExecutionRateOne) {
  const Scene& scene = DemoScene();
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  const VerificationResult v = VerifyPlan(scene, plan);
  ASSERT_EQ(v.trajectories.size(), 3u);
  EXPECT_EQ(v.execution_rate, 1.0);
  EXPECT_TRUE(v.all_pass());
  EXPECT_FALSE(v.robustness.has_value());  // robustness_samples = 0.
  EXPECT_GT(v.min_clearance.distance, scene.verification.clearance_margin);
  for (const TrajectoryCheck& check : v.trajectories) {
    SCOPED_TRACE(check.name);
    EXPECT_TRUE(check.ok) << check.failure << ": " << check.detail;
    EXPECT_EQ(check.failure, "");
    const int i = scene.FindTrajectory(check.name);
    const double length =
        (scene.X_WP * scene.trajectories[i].p_PG - scene.X_WP * scene.trajectories[i].p_PE).norm();
    // At most 1 mm apart, entry and target included.
    EXPECT_EQ(check.samples, static_cast<int>(std::ceil(length / 0.001 - 1e-9)) + 1);
    ASSERT_EQ(check.clearance_profile.size(), static_cast<std::size_t>(check.samples));
    EXPECT_EQ(check.clearance_profile.front().first, 0.0);
    EXPECT_EQ(check.clearance_profile.back().first, 1.0);
    double profile_min = std::numeric_limits<double>::infinity();
    for (const auto& [s, d] : check.clearance_profile) profile_min = std::min(profile_min, d);
    EXPECT_EQ(profile_min, check.min_clearance.distance);
    EXPECT_GE(check.worst_condition_number, 1.0);
    EXPECT_LE(check.worst_condition_number, scene.verification.max_condition_number);
    EXPECT_GE(check.min_joint_margin, scene.verification.joint_margin);
    EXPECT_GT(check.j5_distance, 0.1);
    // The reported nearest pair is the nearest pair: a fresh world agrees at that configuration.
    ASSERT_EQ(check.min_clearance_q.size(), 2u);
    const ClearanceRecord brute = BruteForceClearance(scene, plan.placement, check.min_clearance_q);
    EXPECT_NEAR(check.min_clearance.distance, brute.distance, 1e-9);
    EXPECT_EQ(check.min_clearance.body_a, brute.body_a);
    EXPECT_EQ(check.min_clearance.body_b, brute.body_b);
  }
}

TEST(VerifyPlan, NamesTheLinksOfACollidingPlan) {
  const Scene& scene = DemoScene();
  const PlanResult plan = EvaluateScenePlacement(scene, CollidingPlacement());
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;  // Feasible for the J5 cost.
  const VerificationResult v = VerifyPlan(scene, plan);
  EXPECT_LT(v.execution_rate, 1.0);
  // The trajectory where one robot runs into the other (T10 as shipped).
  const auto found =
      std::find_if(v.trajectories.begin(), v.trajectories.end(), CollidesBetweenRobots);
  ASSERT_NE(found, v.trajectories.end());
  const TrajectoryCheck& hit = *found;
  EXPECT_FALSE(hit.ok);
  EXPECT_EQ(hit.failure_s, 0.0);  // Already at the entry, where the guide holds the tube.
  EXPECT_LT(hit.failure_value, 0.0);
  const std::string pair = hit.failure_bodies[0] + " and " + hit.failure_bodies[1];
  EXPECT_THAT(hit.detail, HasSubstr("collision between " + pair));
  EXPECT_THAT(hit.detail, HasSubstr("at s = 0.000"));
  // The first overlap is the nearest pair of a fresh world at the entry configuration.
  std::vector<JointVector> q_entry;
  for (int r = 0; r < 2; ++r) {
    for (const PoseRecord& pose : plan.trajectories[scene.FindTrajectory(hit.name)].poses) {
      if (pose.robot == r && pose.s == 0.0) q_entry.push_back(pose.q);
    }
  }
  ASSERT_EQ(q_entry.size(), 2u);
  const ClearanceRecord at_entry = BruteForceClearance(scene, plan.placement, q_entry);
  EXPECT_EQ(at_entry.body_a, hit.failure_bodies[0]);
  EXPECT_EQ(at_entry.body_b, hit.failure_bodies[1]);
  EXPECT_NEAR(at_entry.distance, hit.failure_value, 1e-9);
  EXPECT_LE(v.min_clearance.distance, hit.min_clearance.distance);
  // The deepest overlap along it is where the fresh world says.
  const ClearanceRecord brute = BruteForceClearance(scene, plan.placement, hit.min_clearance_q);
  EXPECT_NEAR(hit.min_clearance.distance, brute.distance, 1e-9);
  EXPECT_EQ(hit.min_clearance.body_a, brute.body_a);
  EXPECT_EQ(hit.min_clearance.body_b, brute.body_b);
}

// The instrument runs through the guide tube: without that allowed contact every trajectory
// fails on the two tools, and the message says which entry of allowed_contacts would allow it.
TEST(VerifyPlan, SuggestsTheAllowedContactWhenTheTwoToolsMeet) {
  Scene scene = DemoScene();
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  ASSERT_EQ(VerifyPlan(scene, plan).execution_rate, 1.0);
  const size_t before = scene.allowed_contacts.size();
  std::erase_if(scene.allowed_contacts, [](const auto& pair) {
    return pair.first.ends_with("/tool") && pair.second.ends_with("/tool");
  });
  ASSERT_EQ(scene.allowed_contacts.size(), before - 1);
  const VerificationResult v = VerifyPlan(scene, plan);
  ASSERT_FALSE(v.trajectories.empty());
  for (const TrajectoryCheck& check : v.trajectories) {
    EXPECT_FALSE(check.ok) << check.name;
    EXPECT_THAT(check.detail, HasSubstr("collision between guide/tool and instrument/tool"));
    EXPECT_THAT(check.detail,
                HasSubstr("list [guide/tool, instrument/tool] under allowed_contacts"));
  }
}

TEST(VerifyPlan, ReportsAnUnreachableTargetWhereTheLineLeavesTheWorkspace) {
  SingleRobotCase c = InstrumentAlone();
  // Forward from the robot and 30 deg down, 0.7 m long: the arm runs out of reach on the way.
  const Vector3 d_B(std::cos(DegToRad(30.0)), 0.0, -std::sin(DegToRad(30.0)));
  const Vector3 p_BE(0.95, 0.05, 0.45);
  const double length = 0.7;
  SetTrajectory(&c, p_BE, p_BE + length * d_B);
  // Only reach may stop it: no margin, no condition-number bound near the stretched elbow.
  c.scene.verification.joint_margin = 0.0;
  c.scene.verification.max_condition_number = 1e12;
  c.scene.verification.max_joint_step = DegToRad(30.0);
  // The cost already finds the target out of reach; the verification must say where.
  const PlanResult plan = EvaluateScenePlacement(c.scene, c.placement);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);

  // Where the wrist centre leaves the sphere the upper arm and forearm can span around the
  // shoulder (A2 axis: 0.4 m up, 0.025 m towards the wrist): |p_C - p_S| = c2 + sqrt(c3^2 + a2^2)
  // (the KR6 R900's OPW parameters). The wrist centre is fixed in the TCP frame (p_TJ5: with the
  // drill mounted across the flange, 0.30 m behind the bit tip and 0.18 m beside the axis), and
  // the TCP frame along the line is ToolPose's at the placement's roll.
  const Vector3 p_TC = CostModel(c.scene).p_TJ5(0);
  ASSERT_NEAR(p_TC.z(), -0.30, 1e-9);
  ASSERT_NEAR(p_TC.head<2>().norm(), 0.18, 1e-9);
  const double reach = 0.455 + std::hypot(0.42, 0.035);
  const auto excess = [&](double s) {
    const Vector3 p_WQ = c.X_WB * (p_BE + s * length * d_B);
    const Isometry3 X_WT =
        ToolPose(p_WQ, c.X_WB.linear() * d_B, c.X_WB.translation(), c.placement.RollAt(0, 0));
    const Vector3 p_BC = c.X_WB.inverse() * (X_WT * p_TC);
    const Vector3 horizontal(p_BC.x(), p_BC.y(), 0.0);
    const Vector3 p_BS = 0.025 * horizontal.normalized() + Vector3(0, 0, 0.4);
    return (p_BC - p_BS).norm() - reach;
  };
  ASSERT_LT(excess(0.0), 0.0);
  ASSERT_GT(excess(1.0), 0.0);
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) (excess(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);

  const VerificationResult v = VerifyPlan(c.scene, plan);
  const TrajectoryCheck& check = v.trajectories[0];
  EXPECT_EQ(check.name, "line");
  EXPECT_FALSE(check.ok);
  EXPECT_EQ(check.failure, kFailureUnreachable) << check.detail;
  EXPECT_EQ(check.failure_robot, "instrument");
  // The first sample past the boundary: within one 1 mm step after it.
  EXPECT_GE(check.failure_s * length, lo * length - 1e-6);
  EXPECT_LE(check.failure_s * length, lo * length + 0.001 + 1e-6);
  EXPECT_THAT(check.detail, HasSubstr("instrument: no IK solution"));
  EXPECT_THAT(check.detail, HasSubstr(fmt::format("at s = {:.3f}", check.failure_s)));
  EXPECT_EQ(check.samples, static_cast<int>(std::round(check.failure_s * 700)));  // Up to there.
  EXPECT_EQ(v.execution_rate, 0.0);
}

// The first trajectory checked on the plan's own branches and rolls (VerifyPlan would try others
// where they fail).
TrajectoryCheck FirstOnPlannedBranches(const Scene& scene, const PlanResult& plan) {
  CollisionWorld world(scene);
  return CheckTrajectory(scene, plan, 0, &world);
}

TEST(VerifyPlan, FlagsAWristFlipHalfwayAsAJointJump) {
  SingleRobotCase c = InstrumentAlone();
  // A pose with A5 = 0 (flange axis along the forearm: the wrist singularity); a 60 mm line
  // along its tool axis (across the flange, so across the forearm) moves the wrist centre across
  // the forearm and the forearm's direction through the flange axis's: it crosses the
  // singularity halfway, between two samples. The roll keeps the tool's orientation of q_mid.
  JointVector q_mid;
  q_mid << 0.2, -1.3, 1.2, 0.4, 0.0, 0.3;
  const Isometry3 X_BT = TcpPose(*c.scene.robots[0].robot, q_mid);
  const Vector3 d_B = X_BT.linear().col(2);
  const Vector3 p_BM = X_BT.translation() + 0.0004 * d_B;
  c.placement.roll = {{RollOf(c, X_BT)}};
  ASSERT_TRUE(
      ToolPose(c.X_WB * p_BM, c.X_WB.linear() * d_B, c.X_WB.translation(), c.placement.RollAt(0, 0))
          .linear()
          .isApprox(c.X_WB.linear() * X_BT.linear(), 1e-12));
  c.scene.verification.max_condition_number = 1e12;  // Let the jump, not the conditioning, fail.
  SetTrajectory(&c, p_BM - 0.03 * d_B, p_BM + 0.03 * d_B);
  const PlanResult plan = EvaluateScenePlacement(c.scene, c.placement);
  std::cout << "  cost model: " << ToString(plan.status) << " " << plan.reason << "\n";
  const TrajectoryCheck flip = FirstOnPlannedBranches(c.scene, plan);
  EXPECT_FALSE(flip.ok);
  EXPECT_EQ(flip.failure, kFailureJointJump);
  EXPECT_NEAR(flip.failure_s, 0.5, 0.02);
  EXPECT_TRUE(flip.failure_joint == 3 || flip.failure_joint == 5) << flip.failure_joint;
  EXPECT_GT(flip.failure_value, DegToRad(90.0));  // Half a turn of the wrist, not a wobble.
  EXPECT_THAT(flip.detail, HasSubstr("is not continuous"));

  // The same arm with the wrist bent 40 deg (A5), the same 60 mm along its tool axis keep the
  // wrist bent: no flip.
  JointVector q_bent = q_mid;
  q_bent[4] = DegToRad(40.0);
  const Isometry3 X_BT_bent = TcpPose(*c.scene.robots[0].robot, q_bent);
  const Vector3 tilted = X_BT_bent.linear().col(2);
  const Vector3 p_BN = X_BT_bent.translation() + 0.0004 * tilted;
  c.placement.roll = {{RollOf(c, X_BT_bent)}};
  SetTrajectory(&c, p_BN - 0.03 * tilted, p_BN + 0.03 * tilted);
  const PlanResult tilted_plan = EvaluateScenePlacement(c.scene, c.placement);
  EXPECT_EQ(tilted_plan.status, PlanStatus::kFeasible) << tilted_plan.reason;
  const TrajectoryCheck smooth = VerifyPlan(c.scene, tilted_plan).trajectories[0];
  EXPECT_NE(smooth.failure, kFailureJointJump) << smooth.detail;
  EXPECT_TRUE(smooth.ok) << smooth.failure << ": " << smooth.detail;
}

TEST(VerifyPlan, EveryThresholdIsASceneOption) {
  Scene scene = DemoScene();
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  const VerificationResult clean = VerifyPlan(scene, plan);
  ASSERT_TRUE(clean.all_pass());
  const TrajectoryCheck& t2 = clean.trajectories[0];

  Scene strict = scene;
  strict.verification.joint_margin = t2.min_joint_margin + DegToRad(1.0);
  TrajectoryCheck check = FirstOnPlannedBranches(strict, plan);
  EXPECT_EQ(check.failure, kFailureJointLimit);
  EXPECT_GE(check.failure_joint, 0);
  EXPECT_THAT(check.detail, HasSubstr("its limit"));

  strict = scene;
  strict.verification.max_condition_number = t2.worst_condition_number - 0.01;
  check = FirstOnPlannedBranches(strict, plan);
  EXPECT_EQ(check.failure, kFailureSingularity);
  EXPECT_GT(check.failure_value, strict.verification.max_condition_number);

  strict = scene;
  strict.verification.clearance_margin = t2.min_clearance.distance + 0.001;
  check = FirstOnPlannedBranches(strict, plan);
  EXPECT_EQ(check.failure, kFailureClearance);
  EXPECT_GE(check.failure_value, 0.0);
  EXPECT_EQ(check.failure_bodies.size(), 2u);

  strict = scene;
  strict.verification.step = 0.005;
  check = FirstOnPlannedBranches(strict, plan);
  EXPECT_TRUE(check.ok);
  const double length = (scene.trajectories[0].p_PG - scene.trajectories[0].p_PE).norm();
  EXPECT_EQ(check.samples, static_cast<int>(std::ceil(length / 0.005 - 1e-9)) + 1);  // 5 mm steps.
}

TEST(VerifyPlan, RejectsBadOptionsAndPlansOfAnotherScene) {
  Scene scene = DemoScene();
  PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  scene.verification.step = 0.0;
  EXPECT_THAT([&] { VerifyPlan(scene, plan); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("verification.step")));
  scene = DemoScene();
  plan.placement.base_xy.pop_back();
  EXPECT_THAT([&] { VerifyPlan(scene, plan); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("placement has 1 base positions and 2 roll lists")));
}

TEST(VerifyPlan, ReusesAWorldWithTheSameResult) {
  const Scene& scene = DemoScene();
  CollisionWorld world(scene);
  const PlanResult colliding = EvaluateScenePlacement(scene, CollidingPlacement());
  const PlanResult clean = EvaluateScenePlacement(scene, CleanPlacement());
  (void)VerifyPlan(scene, colliding, &world);  // Leaves its poses and cache behind.
  const VerificationResult reused = VerifyPlan(scene, clean, &world);
  const VerificationResult fresh = VerifyPlan(scene, clean);
  ASSERT_EQ(reused.trajectories.size(), fresh.trajectories.size());
  for (std::size_t i = 0; i < fresh.trajectories.size(); ++i) {
    EXPECT_EQ(reused.trajectories[i].clearance_profile, fresh.trajectories[i].clearance_profile);
  }
}

// --- Robustness to registration error. ---------------------------------------------------------

TEST(CheckRobustness, FractionIsAFractionAndTheSameOnEveryRun) {
  Scene scene = DemoScene();
  scene.verification.robustness_samples = 6;
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  CollisionWorld world(scene);
  const RobustnessResult first = CheckRobustness(scene, plan, &world);
  const RobustnessResult second = CheckRobustness(scene, plan, &world);
  EXPECT_EQ(first.samples, 6);
  EXPECT_GE(first.executable_fraction, 0.0);
  EXPECT_LE(first.executable_fraction, 1.0);
  EXPECT_EQ(first.executable_fraction, second.executable_fraction);
  EXPECT_EQ(first.worst_min_clearance, second.worst_min_clearance);
  EXPECT_EQ(first.worst_failure, second.worst_failure);
  EXPECT_EQ(first.translation, 0.002);
  EXPECT_EQ(first.rotation, DegToRad(2.0));
  // VerifyPlan attaches the same result.
  const VerificationResult v = VerifyPlan(scene, plan, &world);
  ASSERT_TRUE(v.robustness.has_value());
  EXPECT_EQ(v.robustness->executable_fraction, first.executable_fraction);
  EXPECT_LE(v.robustness->worst_min_clearance, v.min_clearance.distance + 0.01);

  // No error: every sample is the plan itself.
  scene.verification.robustness_translation = 0.0;
  scene.verification.robustness_rotation = 0.0;
  const RobustnessResult exact = CheckRobustness(scene, plan, &world);
  EXPECT_EQ(exact.executable_fraction, 1.0);
  EXPECT_EQ(exact.worst_min_clearance, v.min_clearance.distance);
  EXPECT_EQ(exact.worst_failure, "");

  // Ten centimetres and 20 degrees of error break it, and the report says how.
  scene.verification.robustness_translation = 0.10;
  scene.verification.robustness_rotation = DegToRad(20.0);
  const RobustnessResult broken = CheckRobustness(scene, plan, &world);
  EXPECT_LT(broken.executable_fraction, 1.0);
  EXPECT_THAT(broken.worst_failure, HasSubstr("perturbation "));
}

TEST(CheckRobustness, TheSameOnAnyNumberOfThreads) {
  // Perturbations large enough that some fail, so that the worst one is chosen among several.
  Scene scene = DemoScene();
  scene.verification.robustness_samples = 7;
  scene.verification.robustness_translation = 0.05;
  scene.verification.robustness_rotation = DegToRad(10.0);
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  CollisionWorld world(scene);
  const double before = VerifyPlan(scene, plan, &world).min_clearance.distance;
  scene.options.threads = 1;
  const RobustnessResult one = CheckRobustness(scene, plan, &world);
  ASSERT_GT(one.executable_fraction, 0.0);
  ASSERT_LT(one.executable_fraction, 1.0);
  for (const int threads : {2, 3, 16}) {
    scene.options.threads = threads;
    const RobustnessResult many = CheckRobustness(scene, plan, &world);
    EXPECT_EQ(many.executable_fraction, one.executable_fraction) << threads << " threads";
    EXPECT_EQ(many.worst_min_clearance, one.worst_min_clearance) << threads << " threads";
    EXPECT_EQ(many.worst_failure, one.worst_failure) << threads << " threads";
  }
  // The caller's world, which worker 0 used, is left as the scene has it.
  scene.verification.robustness_samples = 0;
  EXPECT_EQ(VerifyPlan(scene, plan, &world).min_clearance.distance, before);
}

TEST(CheckRobustness, CarriesTheHeadWithThePatient) {
  // The default scene's guide alone over the head sphere at P's origin, its tube tip 3 mm above
  // the skull on a radial trajectory, no contact allowed: the tube's end face is the nearest
  // body to the head. A registration error moves P, and the head with it, so the gap stays 3 mm
  // in every sample; a head left behind would change it by up to the error.
  Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  scene.robots = {scene.robots[0]};
  scene.allowed_contacts.clear();
  scene.environment.erase(
      std::remove_if(scene.environment.begin(), scene.environment.end(),
                     [](const EnvironmentObject& object) { return object.name != "head"; }),
      scene.environment.end());
  ASSERT_EQ(scene.environment.size(), 1u);
  const double radius = scene.environment[0].shape.shape.radius;
  const Vector3 u_P = Vector3(0.0252, 0.0177, 0.0846).normalized();
  scene.trajectories = {Trajectory{"radial", (radius + 0.003) * u_P, 0.07 * u_P}};  // In P.
  scene.verification.clearance_margin = 0.001;
  scene.verification.robustness_samples = 8;
  scene.verification.robustness_translation = 0.003;
  scene.verification.robustness_rotation = 0.0;
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;

  const VerificationResult v = VerifyPlan(scene, plan);
  ASSERT_TRUE(v.all_pass());
  EXPECT_EQ(v.min_clearance.body_b, "head");
  EXPECT_NEAR(v.min_clearance.distance, 0.003, 1e-6);
  ASSERT_TRUE(v.robustness.has_value());
  EXPECT_EQ(v.robustness->executable_fraction, 1.0);
  EXPECT_NEAR(v.robustness->worst_min_clearance, v.min_clearance.distance, 1e-6);

  // The world it used is left with the head where the scene has it.
  CollisionWorld world(scene);
  const RobustnessResult again = CheckRobustness(scene, plan, &world);
  EXPECT_EQ(again.worst_min_clearance, v.robustness->worst_min_clearance);
  EXPECT_EQ(VerifyPlan(scene, plan, &world).min_clearance.distance, v.min_clearance.distance);
}

// --- The vendor meshes. ------------------------------------------------------------------------

TEST(VerifyPlan, RunsOnTheVendorCollisionMeshesWhenPresent) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  Scene scene = DemoScene();
  for (SceneRobot& robot : scene.robots) {
    RobotLoadOptions options;
    options.package_paths = {vendor};
    options.tool_file = robot.tool_path;
    robot.robot = std::make_shared<const Robot>(
        LoadRobotFromUrdf(vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf", options));
    ASSERT_EQ(robot.robot->links()[1].collision[0].shape.kind, ShapeKind::kMesh);
  }
  const PlanResult plan = EvaluateScenePlacement(scene, CleanPlacement());
  const VerificationResult v = VerifyPlan(scene, plan);
  EXPECT_TRUE(v.all_pass());
  EXPECT_GT(v.min_clearance.distance, scene.verification.clearance_margin);
  EXPECT_LT(v.min_clearance.distance, 0.2);
}

// The default phantom with two vendor KR6 R900 and their meshes, at the default weights: planned
// clear of collisions and verified, robustness included (tests/planner/data/vendor_dual_kr6.yaml).
TEST(VerifyPlan, PlansTheVendorMeshSceneCollisionFreeAtTheDefaultWeights) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  const Scene scene =
      LoadScene(roboplace::testing::SourcePath("tests/planner/data/vendor_dual_kr6.yaml"));
  ASSERT_EQ(scene.robots[0].robot->links()[1].collision[0].shape.kind, ShapeKind::kMesh);
  EXPECT_GT(scene.weights.k_clearance, 0.0);  // Not in the file: the default.
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  const VerificationResult v = VerifyPlan(scene, plan);
  for (const TrajectoryCheck& check : v.trajectories) {
    EXPECT_TRUE(check.ok) << check.name << ": " << check.detail;
  }
  EXPECT_GT(v.min_clearance.distance, scene.verification.clearance_margin);
  ASSERT_TRUE(v.robustness.has_value());
  EXPECT_EQ(v.robustness->samples, scene.verification.robustness_samples);
  // The reported minimum is exact: a fresh world at its configuration measures the same.
  for (const TrajectoryCheck& check : v.trajectories) {
    if (check.min_clearance.body_a != v.min_clearance.body_a ||
        check.min_clearance.distance != v.min_clearance.distance) {
      continue;
    }
    CollisionWorld world(scene);
    for (int r = 0; r < 2; ++r) {
      world.SetConfiguration(r, BasePose(scene, plan.placement, r), check.min_clearance_q[r]);
    }
    EXPECT_NEAR(world.MinimumClearance().distance, v.min_clearance.distance, 1e-12);
  }
}

// Two vendor KR6 free on the floor around a higher head, one roll per robot, the default weights:
// the first search's plan fails its check, and a replan with a later seed passes it
// (tests/planner/data/vendor_dual_kr6_high.yaml).
TEST(PlanAndVerify, ReplansTheVendorMeshSceneWhoseFirstPlanFailsItsCheck) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  Scene scene =
      LoadScene(roboplace::testing::SourcePath("tests/planner/data/vendor_dual_kr6_high.yaml"));
  scene.verification.robustness_samples = 0;
  scene.options.replans = 0;
  const PlanResult first = PlanAndVerify(scene);
  ASSERT_TRUE(first.cost.feasible);
  EXPECT_EQ(first.status, PlanStatus::kInfeasible);
  EXPECT_THAT(first.reason, HasSubstr("verification failed"));

  scene.options.replans = 3;
  const PlanResult plan = PlanAndVerify(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_GT(plan.solver.rounds, 1);
  EXPECT_EQ(plan.solver.seed, scene.options.seed + plan.solver.rounds - 1);
  ASSERT_TRUE(plan.verification.has_value());
  EXPECT_TRUE(plan.verification->all_pass());
  EXPECT_GT(plan.verification->min_clearance.distance, scene.verification.clearance_margin);
}

// Three vendor robots (two KR6 R900, a UR5 guide) with their meshes free on the floor beside a
// table, one roll per robot, the default weights: planned clear and verified
// (tests/planner/data/vendor_two_kr6_ur5.yaml).
TEST(PlanAndVerify, PlansThreeVendorRobotsWithOneRollEachCollisionFree) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  Scene scene =
      LoadScene(roboplace::testing::SourcePath("tests/planner/data/vendor_two_kr6_ur5.yaml"));
  ASSERT_EQ(scene.robots.size(), 3u);
  scene.verification.robustness_samples = 0;
  const PlanResult plan = PlanAndVerify(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  ASSERT_TRUE(plan.verification.has_value());
  EXPECT_TRUE(plan.verification->all_pass());
  EXPECT_GT(plan.verification->min_clearance.distance, scene.verification.clearance_margin);
}

// A plan that fails at the nominal patient pose is not re-checked under perturbed poses.
TEST(VerifyPlan, SkipsTheRobustnessSamplesOfAPlanThatFailsNominally) {
  Scene j5_only = DemoScene();
  j5_only.weights.k_clearance = 0.0;
  const PlanResult plan = Plan(j5_only);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  j5_only.verification.robustness_samples = 8;
  const VerificationResult v = VerifyPlan(j5_only, plan);
  ASSERT_FALSE(v.all_pass());
  EXPECT_FALSE(v.robustness.has_value());
}

// --- The clearance term in the optimization: data/scenes/clearance_demo.yaml. ------------------

std::string Summary(const PlanResult& plan, const VerificationResult& v) {
  std::string text = fmt::format(
      "guide ({:.3f}, {:.3f}) roll {:.1f} deg, instrument ({:.3f}, {:.3f}) roll {:.1f} deg; "
      "execution rate {:.2f}, min clearance {:.1f} mm ({} - {})",
      plan.placement.base_xy[0].x(), plan.placement.base_xy[0].y(),
      RadToDeg(plan.placement.roll[0][0]), plan.placement.base_xy[1].x(),
      plan.placement.base_xy[1].y(), RadToDeg(plan.placement.roll[1][0]), v.execution_rate,
      1000.0 * v.min_clearance.distance, v.min_clearance.body_a, v.min_clearance.body_b);
  for (const TrajectoryCheck& check : v.trajectories) {
    text += fmt::format("\n    {}: {}", check.name, check.ok ? "ok" : check.detail);
  }
  return text;
}

TEST(ClearanceDemo, J5SeparationAloneLeavesALinkCollisionThatTheClearanceTermRemoves) {
  Scene j5_only = DemoScene();
  ASSERT_GT(j5_only.weights.k_clearance, 0.0);
  j5_only.weights.k_clearance = 0.0;
  const PlanResult j5_plan = Plan(j5_only);
  ASSERT_EQ(j5_plan.status, PlanStatus::kFeasible) << j5_plan.reason;
  const VerificationResult j5_check = VerifyPlan(j5_only, j5_plan);

  const Scene& scene = DemoScene();
  PlannerSettings settings;
  settings.clearance = MakeClearanceTerm(scene);
  const PlanResult plan = Plan(scene, settings);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_GT(plan.cost.clearance, 0.0);  // The term was evaluated and weighed in.
  const VerificationResult check = VerifyPlan(scene, plan);

  std::cout << "  J5 separation alone:  " << Summary(j5_plan, j5_check) << "\n"
            << "  with clearance term:  " << Summary(plan, check) << "\n";
  RecordProperty("j5_only_plan", Summary(j5_plan, j5_check));
  RecordProperty("clearance_plan", Summary(plan, check));

  // J5 alone: some trajectory has one robot's link inside the other robot.
  EXPECT_TRUE(std::any_of(j5_check.trajectories.begin(), j5_check.trajectories.end(),
                          CollidesBetweenRobots));
  EXPECT_LT(j5_check.min_clearance.distance, 0.0);
  // With the clearance term every trajectory executes with room to spare.
  EXPECT_EQ(check.execution_rate, 1.0);
  EXPECT_GT(check.min_clearance.distance, 0.01);
}

// A trajectory the plan's branch fails is executed on another branch of the same robot, and the
// check says which; with every alternative failing too, it stays a failure.
TEST(VerifyPlan, ExecutesATrajectoryOnAnotherBranchWhenThePlansFails) {
  Scene scene = DemoScene();
  scene.verification.robustness_samples = 0;
  const PlanResult good = EvaluateScenePlacement(scene, CleanPlacement());
  const VerificationResult planned = VerifyPlan(scene, good);
  ASSERT_TRUE(planned.all_pass());
  for (const TrajectoryCheck& t : planned.trajectories) EXPECT_EQ(t.fallback, "");

  // The instrument's entry record of the first trajectory moved to a branch that fails it.
  PlanResult bad = good;
  PoseRecord* record = nullptr;
  for (PoseRecord& pose : bad.trajectories[0].poses) {
    if (pose.robot == 1 && pose.at_entry) record = &pose;
  }
  ASSERT_NE(record, nullptr);
  const IkBranch original = record->branch;
  CollisionWorld world(scene);
  bool found = false;
  for (int b = 0; b < 8 && !found; ++b) {
    if (IkBranch::FromIndex(b) == original) continue;
    record->branch = IkBranch::FromIndex(b);
    found = !CheckTrajectory(scene, bad, 0, &world).ok;
  }
  ASSERT_TRUE(found) << "every branch executes the first trajectory";
  const TrajectoryCheck failing = CheckTrajectory(scene, bad, 0, &world);

  const VerificationResult v = VerifyPlan(scene, bad);
  ASSERT_FALSE(v.trajectories.empty());
  const TrajectoryCheck& first = v.trajectories[0];
  EXPECT_TRUE(first.ok) << first.failure << ": " << first.detail;
  EXPECT_THAT(first.fallback, HasSubstr(scene.robots[1].name + ": branch "));
  EXPECT_EQ(first.planned_failure, failing.failure + ": " + failing.detail);
  for (std::size_t i = 1; i < v.trajectories.size(); ++i) EXPECT_EQ(v.trajectories[i].fallback, "");
  EXPECT_TRUE(v.all_pass());
}

// The library's planning call verifies: the default scene's plan comes back feasible with its
// check attached and passing; the paper's formulation, whose plan collides, comes back
// infeasible, its reason the first failing trajectory and why the links were not weighted.
TEST(PlanAndVerify, NeverReturnsAFeasiblePlanThatFailsItsCheck) {
  Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  scene.verification.robustness_samples = 0;
  const PlanResult plan = PlanAndVerify(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  ASSERT_TRUE(plan.verification.has_value());
  EXPECT_TRUE(plan.verification->all_pass());

  Scene paper = LoadScene(roboplace::testing::DataPath("scenes/paper_ronna.yaml"));
  paper.verification.robustness_samples = 0;
  const PlanResult collides = PlanAndVerify(paper);
  EXPECT_TRUE(collides.cost.feasible);  // Every criterion is finite: only the check fails it.
  EXPECT_EQ(collides.status, PlanStatus::kInfeasible);
  ASSERT_TRUE(collides.verification.has_value());
  EXPECT_FALSE(collides.verification->all_pass());
  EXPECT_THAT(collides.reason, HasSubstr("verification failed: trajectory "));
  EXPECT_THAT(collides.reason, HasSubstr("weights.k_clearance is 0"));
}

// A plan whose check fails is planned again with the next seeds (options.replans): the kept
// plan is the first that passes, else the one executing the most trajectories, the earliest of
// equals; the record names its seed and sums the searches. The paper's scene with one roll per
// robot fails one trajectory (R05) whatever the seed.
TEST(PlanAndVerify, PlansAgainWithTheNextSeedsWhileTheCheckFails) {
  Scene scene = LoadScene(roboplace::testing::DataPath("scenes/paper_ronna_clearance.yaml"));
  scene.verification.robustness_samples = 0;
  scene.options.replans = 2;
  const PlanResult kept = PlanAndVerify(scene);
  EXPECT_EQ(kept.status, PlanStatus::kInfeasible);
  EXPECT_EQ(kept.solver.rounds, 3);

  // The same three searches one at a time.
  std::vector<PlanResult> rounds;
  int evaluations = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    Scene seeded = scene;
    seeded.options.seed = seed;
    seeded.options.replans = 0;
    rounds.push_back(PlanAndVerify(seeded));
    EXPECT_EQ(rounds.back().solver.rounds, 1);
    EXPECT_EQ(rounds.back().solver.seed, seed);
    ASSERT_TRUE(rounds.back().verification.has_value());
    evaluations += rounds.back().solver.evaluations;
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    if (rounds[k].verification->execution_rate > rounds[best].verification->execution_rate) {
      best = k;
    }
  }
  EXPECT_EQ(kept.solver.seed, rounds[best].solver.seed);
  EXPECT_EQ(kept.solver.evaluations, evaluations);
  EXPECT_EQ(kept.cost.Q, rounds[best].cost.Q);
  EXPECT_EQ(kept.reason, rounds[best].reason);
  // Its history continues the searches before it.
  ASSERT_FALSE(kept.solver.history.empty());
  int before = 0;
  for (std::size_t k = 0; k < best; ++k) before += rounds[k].solver.evaluations;
  EXPECT_EQ(kept.solver.history.front().first, rounds[best].solver.history.front().first + before);

  // Without the clearance term the search does not see the links: one search.
  Scene paper = LoadScene(roboplace::testing::DataPath("scenes/paper_ronna.yaml"));
  paper.verification.robustness_samples = 0;
  paper.options.replans = 2;
  const PlanResult pure = PlanAndVerify(paper);
  EXPECT_EQ(pure.status, PlanStatus::kInfeasible);
  EXPECT_EQ(pure.solver.rounds, 1);
}

// A scene whose search finds no reachable placement is not planned again: another seed would not
// reach what the criteria cannot.
TEST(PlanAndVerify, DoesNotPlanAgainWhatTheSearchFindsUnreachable) {
  Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  scene.verification.robustness_samples = 0;
  scene.trajectories[0].p_PG = scene.trajectories[0].p_PE + Vector3(0.0, 0.0, -3.0);
  const PlanResult plan = PlanAndVerify(scene);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_FALSE(plan.verification.has_value());
  EXPECT_EQ(plan.solver.rounds, 1);
}

}  // namespace
}  // namespace roboplace::planner
