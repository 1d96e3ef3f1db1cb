// The shipped paper scene (data/scenes/paper_ronna.yaml): the paper's problem as it poses it,
// planned by the paper's search, and what the execution check finds of the plan.
#include <gtest/gtest.h>

#include <string>

#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verify.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

Scene PaperScene() {
  return LoadScene(roboplace::testing::SourcePath("data/scenes/paper_ronna.yaml"));
}

TEST(PaperScene, PosesThePapersProblem) {
  const Scene scene = PaperScene();
  ASSERT_EQ(scene.robots.size(), 2u);
  EXPECT_EQ(scene.options.roll, RollMode::kPerRobot);
  EXPECT_EQ(NumVariables(scene), 6);  // x, y of each base, one roll per robot
  EXPECT_EQ(scene.weights.k1, 0.1);
  EXPECT_EQ(scene.weights.k2, 0.6);
  EXPECT_EQ(scene.weights.k3, 0.3);
  EXPECT_EQ(scene.weights.k_clearance, 0.0);
  EXPECT_GT(scene.trajectories.size(), 30u);
  // One floor region for both bases: nothing but the separation criterion keeps them apart.
  for (const SceneRobot& robot : scene.robots) {
    EXPECT_FALSE(robot.bounds.has_value()) << robot.name;
    EXPECT_TRUE(robot.start.has_value()) << robot.name;  // The paper's initial guess.
  }
}

// The paper's search (one Nelder-Mead from the initial guess) reaches every pose with every
// criterion finite, and the execution check still rejects the plan: the J5 distance keeps the
// wrists apart, not the links (docs/studies.md, "The paper's problem").
TEST(PaperScene, ThePapersSearchReachesEveryPoseAndItsPlanFailsTheExecutionCheck) {
  Scene scene = PaperScene();
  scene.options.solver = SolverKind::kNelderMead;
  scene.options.starts = 1;
  scene.verification.robustness_samples = 0;
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_EQ(Plan(scene).cost.Q, plan.cost.Q);  // The same search, the same plan.
  const VerificationResult v = VerifyPlan(scene, plan);
  EXPECT_FALSE(v.all_pass());
  EXPECT_LT(v.min_clearance.distance, scene.verification.clearance_margin);
  EXPECT_GT(v.execution_rate, 0.5);
}

}  // namespace
}  // namespace roboplace::planner
