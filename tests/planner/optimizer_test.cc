// The optimizer: it recovers the optimum of a small scene found by exhaustive search, reproduces
// the paper's Fig. 2 trends, is deterministic for a seed whatever the threads, respects bounds,
// reports infeasible scenes with their reason, and Ceres' numeric gradient matches finite
// differences where Q is smooth.
#include "roboplace/planner/optimizer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/plan.h"
#include "search/local_search.h"
#include "search/search_steps.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;

// The shipped default: one roll per trajectory and robot, the FCL clearance term on.
const Scene& DefaultScene() {
  static const Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  return scene;
}

// The paper's setting on the same phantom, robots and tools: one roll per robot (6 variables),
// no clearance term (tests/planner/data/dual_kr6_per_robot.yaml).
const Scene& PaperScene() {
  static const Scene scene =
      LoadScene(testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"));
  return scene;
}

// The shipped single-KR6 scene with the paper's objective: one roll, no clearance term.
Scene SingleKr6PaperObjective() {
  Scene scene = LoadScene(testing::DataPath("scenes/single_kr6.yaml"));
  scene.options.roll = RollMode::kPerRobot;
  scene.weights.k_clearance = 0.0;
  return scene;
}

// One KR6 with the guide tube and three trajectories: three variables (x, y, roll), small enough
// for a dense grid search to give the optimum. Q has two basins here, rolls near -40 and 140 deg
// (Q 0.773 and 0.740); the 8 starts of seed 1 all end in the worse one, 16 find the better.
Scene SmallScene() {
  Scene scene = SingleKr6PaperObjective();
  scene.trajectories.resize(3);
  scene.robots[0].bounds = Bounds{-0.6, 0.4, -1.0, -0.45};
  scene.options.starts = 16;
  return scene;
}

TEST(Plan, RecoversTheOptimumOfAGridSearch) {
  const Scene scene = SmallScene();
  const CostModel model(scene);
  ASSERT_EQ(model.num_variables(), 3);
  auto ws = model.MakeWorkspace();
  // The optimum by exhaustive search: a 2 cm / 5 deg grid, then a 2 mm / 0.5 deg grid around
  // its best cell.
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  auto search = [&](double x0, double x1, double dx, double y0, double y1, double dy, double a0,
                    double a1, double da) {
    for (double x = x0; x <= x1 + 1e-9; x += dx) {
      for (double y = y0; y <= y1 + 1e-9; y += dy) {
        for (double a = a0; a <= a1 + 1e-9; a += da) {
          const std::vector<double> v = {x, y, DegToRad(a)};
          const double Q = model.Evaluate(v.data(), ws.get());
          if (Q < best) best = Q, best_x = v;
        }
      }
    }
  };
  search(-0.6, 0.4, 0.02, -1.0, -0.45, 0.02, -180, 175, 5);
  ASSERT_LT(best, model.infeasible_offset());
  const std::vector<double> coarse = best_x;
  const double a = RadToDeg(coarse[2]);
  search(std::max(-0.6, coarse[0] - 0.02), std::min(0.4, coarse[0] + 0.02), 0.002,
         std::max(-1.0, coarse[1] - 0.02), std::min(-0.45, coarse[1] + 0.02), 0.002, a - 5, a + 5,
         0.5);
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_LE(plan.cost.Q, best + 1e-9);          // at least as good as the grid
  EXPECT_GE(plan.cost.Q, best - 0.002 * best);  // which is within 0.2 % of it
  EXPECT_NEAR(plan.placement.base_xy[0].x(), best_x[0], 0.01);
  EXPECT_NEAR(plan.placement.base_xy[0].y(), best_x[1], 0.01);
  // Q is flat along the roll near the optimum: a plan 2-3 degrees from the grid's best roll can
  // be better than it (the grid's step is 0.5 degrees, 2 mm).
  EXPECT_NEAR(WrapToPi(plan.placement.roll[0][0] - best_x[2]), 0.0, DegToRad(4.0));
}

// Mean distance from each robot's shoulder (joint-2 height on the base axis) to its targets.
double MeanReach(const Scene& scene, const PlanResult& plan) {
  double sum = 0.0;
  int count = 0;
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const Isometry3 X_WB = BasePose(scene, plan.placement, static_cast<int>(r));
    for (const Trajectory& t : scene.trajectories) {
      sum += (scene.X_WP * t.p_PG - X_WB.translation()).norm();
      ++count;
    }
  }
  return sum / count;
}

TEST(Plan, ReproducesThePapersFigure2Trends) {
  // Figure 2: joint-limit avoidance alone pushes the targets far out (the arm stretched); the
  // condition number alone and the two balanced keep them much nearer. Wide bounds so that they
  // do not decide. The paper also has the balanced plan between the two in reach; with the tools
  // mounted across the flange (the wrist 0.18 m beside the trajectory) the best-conditioned
  // placement is not the nearest one (k1 only: 0.71 m, balanced: 0.67 m on this scene), so
  // the balance is checked on the two criteria themselves: each weight gets the plan that is best
  // in its own criterion, and the balanced plan lies between them in both.
  Scene scene = SingleKr6PaperObjective();
  scene.robots[0].bounds = Bounds{-1.2, 1.2, -1.2, -0.3};
  struct Outcome {
    double reach, c, phi;
  };
  auto plan_with = [&](double k1, double k2) {
    Scene s = scene;
    s.weights.k1 = k1, s.weights.k2 = k2, s.weights.k3 = 0.0;
    const PlanResult plan = Plan(s);
    EXPECT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
    return Outcome{MeanReach(s, plan), plan.cost.c[0], plan.cost.phi[0]};
  };
  const Outcome near = plan_with(1.0, 0.0);
  const Outcome far = plan_with(0.0, 1.0);
  const Outcome balanced = plan_with(0.1, 0.6);
  EXPECT_GT(far.reach - std::max(near.reach, balanced.reach), 0.05);
  EXPECT_LT(near.c, balanced.c);
  EXPECT_LT(balanced.c, far.c);
  EXPECT_LT(far.phi, balanced.phi);
  EXPECT_LT(balanced.phi, near.phi);
}

std::string WithoutTiming(const Scene& scene, const PlanResult& plan) {
  nlohmann::json j = PlanToJson(scene, plan);
  j.erase("timing");
  return j.dump(2);
}

TEST(Plan, IsDeterministicForASeedWhateverTheThreads) {
  Scene scene = DefaultScene();
  scene.options.threads = 1;
  const std::string one = WithoutTiming(scene, Plan(scene));
  EXPECT_EQ(WithoutTiming(scene, Plan(scene)), one);
  scene.options.threads = 2;
  EXPECT_EQ(WithoutTiming(scene, Plan(scene)), one);
  scene.options.threads = 3;
  EXPECT_EQ(WithoutTiming(scene, Plan(scene)), one);
  scene.options.seed = 2;
  scene.options.threads = 1;
  EXPECT_NE(WithoutTiming(scene, Plan(scene)), one);
}

// With collision meshes too: their hulls are made on several threads, and no distance depends on
// which thread made which.
TEST(Plan, IsDeterministicWhateverTheThreadsWithVendorMeshes) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  Scene scene =
      LoadScene(roboplace::testing::SourcePath("tests/planner/data/vendor_dual_kr6.yaml"));
  scene.options.starts = 2;
  scene.options.threads = 1;
  const std::string one = WithoutTiming(scene, Plan(scene));
  scene.options.threads = 2;
  EXPECT_EQ(WithoutTiming(scene, Plan(scene)), one);
  EXPECT_EQ(WithoutTiming(scene, Plan(scene)), one);
}

TEST(Plan, FillsTheResultAndRespectsTheBounds) {
  const Scene& scene = DefaultScene();
  std::vector<PlanProgress> progress;
  const PlanResult plan = Plan(scene, [&](const PlanProgress& p) { progress.push_back(p); });
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_TRUE(plan.reason.empty());
  for (int r = 0; r < 2; ++r) {
    const Bounds& b = scene.RobotBounds(r);
    EXPECT_GE(plan.placement.base_xy[r].x(), b.x_min);
    EXPECT_LE(plan.placement.base_xy[r].x(), b.x_max);
    EXPECT_GE(plan.placement.base_xy[r].y(), b.y_min);
    EXPECT_LE(plan.placement.base_xy[r].y(), b.y_max);
    ASSERT_EQ(plan.placement.roll[r].size(), scene.trajectories.size());  // per-trajectory
    for (const double roll : plan.placement.roll[r]) {
      EXPECT_GT(roll, -kPi - 1e-12);
      EXPECT_LE(roll, kPi + 1e-12);
    }
  }
  EXPECT_EQ(plan.solver.name, "auto");
  EXPECT_EQ(plan.solver.starts, 8);
  EXPECT_GT(plan.solver.evaluations, 100);
  EXPECT_GT(plan.solver.seconds, 0.0);
  ASSERT_FALSE(plan.solver.history.empty());
  for (size_t k = 1; k < plan.solver.history.size(); ++k) {
    EXPECT_GT(plan.solver.history[k].first, plan.solver.history[k - 1].first);
    EXPECT_LT(plan.solver.history[k].second, plan.solver.history[k - 1].second);
  }
  EXPECT_NEAR(plan.solver.history.back().second, plan.cost.Q, 1e-9 * plan.cost.Q);
  EXPECT_LE(plan.solver.history.back().first, plan.solver.evaluations);
  ASSERT_EQ(plan.trajectories.size(), 10u);
  for (const TrajectoryRecord& t : plan.trajectories) {
    EXPECT_TRUE(t.reachable);
    EXPECT_EQ(t.poses.size(), 3u);
    EXPECT_GT(t.j5_distance, 0.05);
  }
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().stage, "done");
  EXPECT_EQ(progress.back().starts_done, 8);
  EXPECT_EQ(progress.back().evaluations, plan.solver.evaluations);
}

TEST(Plan, RunsEverySolver) {
  Scene scene = PaperScene();
  const double best = Plan(scene).cost.Q;
  for (SolverKind solver : {SolverKind::kNelderMead, SolverKind::kCeres}) {
    scene.options.solver = solver;
    scene.options.starts = 3;
    const PlanResult plan = Plan(scene);
    EXPECT_EQ(plan.solver.name, ToString(solver));
    EXPECT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
    EXPECT_LT(plan.cost.Q, 1.1 * best) << ToString(solver);
  }
}

TEST(Plan, ReportsAnUnreachableTrajectoryWithItsRobot) {
  Scene scene = DefaultScene();
  scene.trajectories[3].p_PE += Vector3(0, 0, 1.5);  // T4 entry 1.5 m above the head
  scene.trajectories[3].p_PG += Vector3(0, 0, 1.5);
  scene.options.starts = 2;
  const PlanResult plan = Plan(scene);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_THAT(plan.reason, HasSubstr("trajectory T4: robot '"));
  EXPECT_THAT(plan.reason, HasSubstr("cannot reach"));
  EXPECT_FALSE(plan.trajectories[3].reachable);
  EXPECT_TRUE(std::isfinite(plan.cost.Q));
}

TEST(Plan, StopsWhenCancelled) {
  std::atomic<bool> cancel{true};
  PlannerSettings settings;
  settings.cancel = &cancel;
  const PlanResult plan = Plan(DefaultScene(), settings);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_EQ(plan.reason, "cancelled");
  EXPECT_LT(plan.solver.evaluations, 200);
}

// The plan of the scene with its own options (8 starts) and with four times as many starts;
// expects both feasible.
std::pair<PlanResult, PlanResult> PlanWithEightAndThirtyTwoStarts(const std::string& scene_file,
                                                                  RollMode roll) {
  Scene scene = LoadScene(testing::DataPath(scene_file));
  EXPECT_EQ(scene.options.roll, roll);
  EXPECT_EQ(scene.options.starts, 8);
  const PlanResult plan = Plan(scene);
  scene.options.starts = 32;
  scene.options.threads = 2;
  const PlanResult many = Plan(scene);
  EXPECT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  EXPECT_EQ(many.status, PlanStatus::kFeasible) << many.reason;
  return {plan, many};
}

TEST(Plan, WithEightStartsMatchesFourTimesAsManyOnTheSingleRobotScene) {
  // The projected search (rolls eliminated): the default starts reach the basin that many starts
  // find.
  const auto [plan, many] =
      PlanWithEightAndThirtyTwoStarts("scenes/single_kr6.yaml", RollMode::kPerTrajectory);
  EXPECT_LE(plan.cost.Q, 1.005 * many.cost.Q);
}

TEST(Plan, WithOneRollPerRobotEightStartsMatchFourTimesAsMany) {
  // One roll per robot: the successive halving of the starts and the hops after the polish reach
  // the basin that many starts find (the guide at the corner of its floor box).
  const auto [plan, many] =
      PlanWithEightAndThirtyTwoStarts("scenes/clearance_demo.yaml", RollMode::kPerRobot);
  EXPECT_LE(plan.cost.Q, 1.005 * many.cost.Q);
  EXPECT_LT(plan.cost.Q, 2.45);
}

// The scene's plan with and without the hops before the polish (per-trajectory rolls).
std::pair<PlanResult, PlanResult> PlanWithAndWithoutHops(const Scene& scene) {
  EXPECT_EQ(scene.options.roll, RollMode::kPerTrajectory);
  PlannerSettings without;
  without.hops = false;
  const PlanResult hopped = Plan(scene);
  const PlanResult unhopped = Plan(scene, without);
  EXPECT_EQ(hopped.status, PlanStatus::kFeasible) << hopped.reason;
  EXPECT_EQ(unhopped.status, PlanStatus::kFeasible) << unhopped.reason;
  EXPECT_GT(hopped.solver.evaluations, unhopped.solver.evaluations);
  return {hopped, unhopped};
}

TEST(Plan, HopsOutOfTheBasinItsStartsEndInWhenEachTrajectoryHasItsOwnRolls) {
  // KR6 + UR5: without the hops the best of the 8 starts polishes to a basin well above the
  // one the hops reach, moving the guide to another cell of its floor box and searching there.
  const Scene scene = LoadScene(testing::DataPath("scenes/phantom_kr6_ur5.yaml"));
  ASSERT_EQ(scene.options.starts, 8);
  const auto [hopped, unhopped] = PlanWithAndWithoutHops(scene);
  EXPECT_LT(hopped.cost.Q, 0.97 * unhopped.cost.Q);
  // The history only ever goes down, the hops' entry included.
  const auto& history = hopped.solver.history;
  for (size_t k = 1; k < history.size(); ++k) {
    EXPECT_LT(history[k].second, history[k - 1].second);
    EXPECT_GT(history[k].first, history[k - 1].first);
  }
  EXPECT_EQ(history.back().second, hopped.cost.Q);
}

TEST(Plan, HopsEndWithinHalfAPercentOfTheStartsWithoutThemWhereTheyMissTheBetterBasin) {
  // Here the hops find a basin better after the short searches that polishes worse than the
  // starts' own. Only the hops' point is polished (polishing both rarely pays on the shipped
  // scenes), and this scene shows the price: at most half a per cent.
  const Scene scene = LoadScene(testing::SourcePath("tests/planner/data/irb120_kr6r700.yaml"));
  const auto [hopped, unhopped] = PlanWithAndWithoutHops(scene);
  EXPECT_LE(hopped.cost.Q, 1.005 * unhopped.cost.Q);
}

// The smallest distance of any joint from its limits over the poses the criteria saw.
double SmallestJointMargin(const Scene& scene, const PlanResult& plan) {
  double smallest = HUGE_VAL;
  for (const TrajectoryRecord& trajectory : plan.trajectories) {
    for (const PoseRecord& pose : trajectory.poses) {
      const Robot& robot = *scene.robots[pose.robot].robot;
      for (int j = 0; j < kNumJoints; ++j) {
        smallest = std::min(
            {smallest, pose.q[j] - robot.lower_limits()[j], robot.upper_limits()[j] - pose.q[j]});
      }
    }
  }
  return smallest;
}

TEST(Plan, KeepsThePlannersJointMarginWhereTheSceneSetsOne) {
  // The default scene plans 3 degrees inside the limits, the check asks 2. The margin the scene
  // sets is kept, the check's when it sets none, and one wider than that plan's own too.
  Scene scene = DefaultScene();
  ASSERT_TRUE(scene.options.planning_joint_margin.has_value());
  ASSERT_NEAR(*scene.options.planning_joint_margin, DegToRad(3), 1e-15);
  ASSERT_NEAR(scene.verification.joint_margin, DegToRad(2), 1e-15);
  const PlanResult planned = Plan(scene);
  ASSERT_EQ(planned.status, PlanStatus::kFeasible) << planned.reason;
  EXPECT_GE(SmallestJointMargin(scene, planned), DegToRad(3) - 1e-9);
  scene.options.planning_joint_margin.reset();
  const PlanResult checked_only = Plan(scene);
  ASSERT_EQ(checked_only.status, PlanStatus::kFeasible) << checked_only.reason;
  const double margin = SmallestJointMargin(scene, checked_only);
  EXPECT_GE(margin, DegToRad(2) - 1e-9);
  // A planner's margin wider than that plan's own is kept as well.
  scene.options.planning_joint_margin = margin + DegToRad(1);
  const PlanResult widened = Plan(scene);
  ASSERT_EQ(widened.status, PlanStatus::kFeasible) << widened.reason;
  EXPECT_GE(SmallestJointMargin(scene, widened), margin + DegToRad(1) - 1e-9);
}

TEST(Plan, RejectsAnInvalidScene) {
  Scene scene = DefaultScene();
  scene.weights = Weights{0, 0, 0, 0, 0};
  EXPECT_THROW(Plan(scene), std::invalid_argument);
}

// With per-trajectory rolls a start is its best draw at its grid rolls, and so is the scene's
// own start: at rolls 0 it would lose to any draw and the engineer's guess would be ignored.
TEST(Plan, ScoresTheScenesStartAtItsBestGridRolls) {
  Scene scene = LoadScene(testing::DataPath("scenes/single_kr6.yaml"));
  ASSERT_EQ(scene.options.roll, RollMode::kPerTrajectory);
  scene.robots[0].start = Vector2(-0.45, -0.7);
  scene.options.starts = 1;
  const CostModel model(scene, MakeClearanceTerm(scene));
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<double> x(model.num_variables(), 0.0);
  x[0] = -0.45, x[1] = -0.7;
  const double at_zero_rolls = model.Evaluate(x.data(), workspace.get());
  model.SelectGridRolls(x.data(), 12, workspace.get());  // the planner's grid for one robot
  const double at_grid_rolls = model.Evaluate(x.data(), workspace.get());
  ASSERT_LT(at_grid_rolls, at_zero_rolls);
  const PlanResult plan = Plan(scene);
  ASSERT_FALSE(plan.solver.history.empty());
  EXPECT_EQ(plan.solver.history.front().second, at_grid_rolls);
  EXPECT_LE(plan.cost.Q, at_grid_rolls);
}

// The hops of one roll per robot turn each robot's roll all the way round at its base: a plan
// whose robot holds its tool half a turn off (its links in the way on every trajectory) gets back
// to its plan's Q, which the +-24 degree turns at the grid's bases do not reach.
TEST(HopRobots, TurnsARobotsRollAllTheWayRound) {
  const Scene scene = LoadScene(testing::DataPath("scenes/clearance_demo.yaml"));
  ASSERT_EQ(scene.options.roll, RollMode::kPerRobot);
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  const CostModel model(scene, MakeClearanceTerm(scene));
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<double> x = Pack(plan.placement);
  const double planned = model.Evaluate(x.data(), workspace.get());
  const int n = static_cast<int>(scene.robots.size());
  x[2 * n] += kPi;  // Robot 0's roll half a turn off.
  double Q = model.Evaluate(x.data(), workspace.get());
  ASSERT_GT(Q, 1.5 * planned);
  int evaluations = 0;
  bool cancelled = false;
  search::HopRobots(model, &x, &Q, &evaluations, &cancelled, nullptr);
  EXPECT_FALSE(cancelled);
  EXPECT_LT(Q, planned * 1.01);
  EXPECT_EQ(Q, model.Evaluate(x.data(), workspace.get()));
}

TEST(Plan, OptimisesOneRollPerTrajectory) {
  Scene scene = PaperScene();
  scene.options.roll = RollMode::kPerTrajectory;
  scene.options.starts = 4;
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
  ASSERT_EQ(plan.placement.roll[0].size(), 10u);
  // More freedom: no worse than one roll per robot with the same starts (up to the search).
  Scene per_robot = PaperScene();
  ASSERT_EQ(per_robot.options.roll, RollMode::kPerRobot);
  per_robot.options.starts = 4;
  EXPECT_LT(plan.cost.Q, Plan(per_robot).cost.Q * 1.01);
}

TEST(CeresGradient, MatchesFiniteDifferencesWhereQIsSmooth) {
  const Scene& scene = PaperScene();
  const CostModel model(scene);
  ASSERT_EQ(model.num_variables(), 6);
  auto ws = model.MakeWorkspace();
  // Inside the feasible region, away from the bounds and branch switches: the paper scene's plan
  // (seed 1), rounded (as FeasiblePoint() in cost_test.cc).
  const std::vector<double> x = {-0.25, -0.70, -0.19, 0.67, 0.61, 0.79};
  ASSERT_LT(model.Evaluate(x.data(), ws.get()), model.infeasible_offset());
  const std::vector<double> gradient = CeresGradient(model, x);
  ASSERT_EQ(gradient.size(), x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double h = 1e-5;
    std::vector<double> plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    const double fd =
        (model.Evaluate(plus.data(), ws.get()) - model.Evaluate(minus.data(), ws.get())) / (2 * h);
    EXPECT_NEAR(gradient[i], fd, 1e-4 * std::max(1.0, std::abs(fd))) << "variable " << i;
  }
}

TEST(LocalSearch, ImprovesOnItsStart) {
  const Scene& scene = PaperScene();
  const CostModel model(scene);
  ASSERT_EQ(model.num_variables(), 6);
  auto ws = model.MakeWorkspace();
  // Some 5-10 cm and 0.3 rad away from the paper scene's plan.
  const std::vector<double> x0 = {-0.30, -0.80, -0.25, 0.75, 0.3, 0.5};
  const double Q0 = model.Evaluate(x0.data(), ws.get());
  for (SolverKind solver : {SolverKind::kNelderMead, SolverKind::kCeres}) {
    double Q = 0.0;
    int evaluations = 0;
    const std::vector<double> x = LocalSearch(model, solver, x0, 2000, &Q, &evaluations);
    EXPECT_LT(Q, Q0) << ToString(solver);
    EXPECT_LE(evaluations, 2100);
    EXPECT_EQ(model.Evaluate(x.data(), ws.get()), Q);
  }
}

// Both robots confined to one small patch of floor: their carts would stand in each other, so the
// plan is never feasible, and the reason says that (not a joint limit or a link collision).
TEST(Plan, BasesForcedIntoOnePatchAreInfeasibleBecauseTheyOverlap) {
  Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  for (SceneRobot& robot : scene.robots) {
    robot.bounds = Bounds{-0.32, -0.28, -0.66, -0.62};
  }
  scene.options.starts = 2;
  const PlanResult plan = Plan(scene);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_NE(plan.reason.find("the bases of guide and instrument overlap"), std::string::npos)
      << plan.reason;
}

}  // namespace
}  // namespace roboplace::planner
