// The shipped paper scene (data/scenes/paper_ronna.yaml): the paper's problem as it poses it,
// planned by the paper's search, what the execution check finds of the plan, its Fig. 3 reading,
// and the variant scenes beside it (docs/studies.md).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/study.h"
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

// The paper's Fig. 3 on its problem over four patient poses, every plan verified, each base on
// its own side (paper_ronna_side_boxes.yaml): the separation criterion moves the J5 points apart
// and keeps the two arms apart on nearly every trajectory where they met without it, and the
// plans still fail the check (the J5 distance does not see the other links: docs/studies.md).
TEST(PaperScene, SeparationKeepsTheArmsApartWhereEachBaseKeepsToItsSide) {
  Fig4Options options;
  options.samples = 4;
  options.jobs = 1;
  const Fig4Result r = RunFig4Study(
      LoadScene(roboplace::testing::SourcePath("data/scenes/paper_ronna_side_boxes.yaml")),
      options);
  ASSERT_EQ(r.fig3_without.feasible, 4);
  ASSERT_EQ(r.fig3_with.feasible, 4);
  EXPECT_GT(r.fig3_with.mean_j5_distance, r.fig3_without.mean_j5_distance + 0.05);
  EXPECT_GT(r.fig3_without.robot_collisions, 10);
  EXPECT_LT(5 * r.fig3_with.robot_collisions, r.fig3_without.robot_collisions);
  EXPECT_GT(r.fig3_with.collisions, 0);
  EXPECT_EQ(r.fig3_with.verified, 0);
}

std::string FromRobotsOn(const std::string& text) { return text.substr(text.find("\nrobots:")); }

// Each variant scene is paper_ronna.yaml with the change its name says and nothing else, so that
// what a study measures on it is the effect of that change.
TEST(PaperScene, VariantsDifferFromThePapersProblemOnlyAsTheirNamesSay) {
  using Edits = std::vector<std::pair<std::string, std::string>>;
  const std::string weights = "weights: {k1: 0.1, k2: 0.6, k3: 0.3, k_clearance: 0}";
  const std::string default_weights = "weights: {k1: 0.1, k2: 0.6, k3: 0.3}";
  const std::vector<std::pair<std::string, Edits>> variants = {
      {"paper_ronna_clearance.yaml", {{weights, default_weights}}},
      {"paper_ronna_clearance_per_trajectory.yaml",
       {{weights, default_weights}, {"roll: per-robot", "roll: per-trajectory"}}},
      {"paper_ronna_side_boxes.yaml",
       {{"    start: {x: -0.6, y: -0.6}          # the initial guess of the paper's single "
         "search\n",
         "    start: {x: -0.6, y: -0.6}          # the initial guess of the paper's single search\n"
         "    bounds: {x: [-0.9, -0.15], y: [-1.2, -0.45]}  # the -y side, clear of the table\n"},
        {"    start: {x: -0.6, y: 0.6}\n",
         "    start: {x: -0.6, y: 0.6}\n"
         "    bounds: {x: [-0.9, 0.1], y: [0.45, 1.2]}      # the +y side\n"}}},
      {"paper_ronna_coaxial.yaml",
       {{"tool: ../tools/guide_tube.yaml", "tool: ../tools/guide_tube_coaxial.yaml"},
        {"tool: ../tools/drill.yaml", "tool: ../tools/drill_coaxial.yaml"}}},
  };
  const std::string paper = FromRobotsOn(
      roboplace::testing::ReadFile(roboplace::testing::SourcePath("data/scenes/paper_ronna.yaml")));
  for (const auto& [file, edits] : variants) {
    std::string expected = paper;
    for (const auto& [from, to] : edits) {
      const std::size_t at = expected.find(from);
      ASSERT_NE(at, std::string::npos) << file << ": " << from;
      ASSERT_EQ(expected.find(from, at + 1), std::string::npos) << file << ": " << from;
      expected.replace(at, from.size(), to);
    }
    const std::string path = roboplace::testing::SourcePath("data/scenes/" + file);
    EXPECT_EQ(FromRobotsOn(roboplace::testing::ReadFile(path)), expected) << file;
    EXPECT_NO_THROW(LoadScene(path)) << file;
  }
  const Scene side =
      LoadScene(roboplace::testing::SourcePath("data/scenes/paper_ronna_side_boxes.yaml"));
  ASSERT_TRUE(side.robots[0].bounds.has_value());
  EXPECT_LT(side.robots[0].bounds->y_max, side.robots[1].bounds->y_min);
  EXPECT_EQ(LoadScene(roboplace::testing::SourcePath("data/scenes/paper_ronna_clearance.yaml"))
                .weights.k_clearance,
            Weights{}.k_clearance);
}

}  // namespace
}  // namespace roboplace::planner
