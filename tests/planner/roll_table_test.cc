// The rolls eliminated for fixed bases: Q_i of one trajectory (CostModel::EvaluateTrajectory)
// against Q, and the grid-roll table (CostModel::SelectGridRolls) against a brute-force search of
// every grid combination, with the clearance term (own pairs, pairs between robots, the bounded
// penalty) and without it, for per-trajectory and shared rolls, and the coordinate sweeps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "search/roll_search.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

double GridRoll(int k, int grid) { return -kPi + 2.0 * kPi * k / grid; }

// The shipped default: two KR6, per-trajectory rolls, the FCL clearance term.
const Scene& DefaultScene() {
  static const Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  return scene;
}

// Bases where the default scene is feasible (a feasible placement, not its plan), rolls 0.
std::vector<double> DefaultBases(const Scene& scene) {
  std::vector<double> x(NumVariables(scene), 0.0);
  x[0] = -0.446, x[1] = -0.647, x[2] = 0.020, x[3] = 0.750;
  return x;
}

std::shared_ptr<const ClearanceTerm> Clearance(const Scene& scene) {
  return scene.weights.k_clearance > 0.0 ? MakeClearanceTerm(scene) : nullptr;
}

TEST(EvaluateTrajectory, IsQWhenTheSceneHasOneTrajectory) {
  Scene scene = DefaultScene();
  scene.trajectories.resize(1);
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  model.SelectGridRolls(x.data(), 12, ws.get());
  const double Q = model.Evaluate(x.data(), ws.get());
  ASSERT_TRUE(model.LastBreakdown(*ws).feasible);
  EXPECT_NEAR(model.EvaluateTrajectory(0, x.data(), ws.get()), Q, 1e-12 * Q);
}

TEST(EvaluateTrajectory, AveragesToQWhenPhiDoesNotCount) {
  // Q = mean of the Q_i exactly but for phi's std over all poses; with k2 = 0 it is exact.
  Scene scene = DefaultScene();
  scene.weights.k2 = 0.0;
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  model.SelectGridRolls(x.data(), 12, ws.get());
  // Some collision, so that the clearance term is tested too.
  x[4] += 0.3;
  const double Q = model.Evaluate(x.data(), ws.get());
  ASSERT_TRUE(model.LastBreakdown(*ws).feasible);
  double mean = 0.0;
  const int T = static_cast<int>(scene.trajectories.size());
  for (int i = 0; i < T; ++i) mean += model.EvaluateTrajectory(i, x.data(), ws.get()) / T;
  EXPECT_NEAR(mean, Q, 1e-12 * Q);
  // And it leaves the breakdown of the last Evaluate() alone.
  EXPECT_EQ(model.LastBreakdown(*ws).Q, Q);
}

TEST(EvaluateTrajectory, DependsOnlyOnTheBasesAndItsOwnRolls) {
  const Scene& scene = DefaultScene();
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  model.SelectGridRolls(x.data(), 12, ws.get());
  const double Q2 = model.EvaluateTrajectory(2, x.data(), ws.get());
  const int T = static_cast<int>(scene.trajectories.size());
  for (int r = 0; r < 2; ++r) {
    for (int i = 0; i < T; ++i) {
      if (i != 2) x[4 + r * T + i] += 1.0;
    }
  }
  EXPECT_EQ(model.EvaluateTrajectory(2, x.data(), ws.get()), Q2);
  x[4 + 2] += 1.0;
  EXPECT_NE(model.EvaluateTrajectory(2, x.data(), ws.get()), Q2);
}

// SelectGridRolls at the bases in x (its rolls ignored) against brute force: the score is the mean
// of the chosen Q_i, and for each trajectory in `checked` (all when empty) no grid combination of
// its rolls, scored with EvaluateTrajectory, has a lower Q_i.
void ExpectBestPerTrajectory(const Scene& scene, int grid, std::vector<double> x,
                             const std::vector<int>& checked = {}) {
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  const int n = static_cast<int>(scene.robots.size());
  const int T = static_cast<int>(scene.trajectories.size());
  const double score = model.SelectGridRolls(x.data(), grid, ws.get());
  double mean = 0.0;
  int feasible = 0;
  for (int i = 0; i < T; ++i) {
    const double chosen = model.EvaluateTrajectory(i, x.data(), ws.get());
    mean += chosen / T;
    feasible += chosen < model.infeasible_offset();
    if (!checked.empty() && std::find(checked.begin(), checked.end(), i) == checked.end()) {
      continue;
    }
    std::vector<double> trial = x;
    int combinations = 1;
    for (int r = 0; r < n; ++r) combinations *= grid;
    for (int code = 0; code < combinations; ++code) {
      int rest = code;
      for (int r = 0; r < n; ++r)
        trial[2 * n + r * T + i] = GridRoll(rest % grid, grid), rest /= grid;
      ASSERT_GE(model.EvaluateTrajectory(i, trial.data(), ws.get()), chosen - 1e-12 * chosen)
          << "trajectory " << i << " combination " << code;
    }
    for (int r = 0; r < n; ++r) {
      // The rolls written are grid rolls.
      const double k = (x[2 * n + r * T + i] + kPi) / (2.0 * kPi / grid);
      EXPECT_NEAR(k, std::round(k), 1e-9);
    }
  }
  EXPECT_NEAR(score, mean, 1e-12 * mean);
  EXPECT_GT(feasible, 0);
}

// A workspace keeps the results of the pairs (and table rows) whose inputs have not changed: a
// sequence of evaluations that moves one variable, one robot or all of them must give, bit for
// bit, what a fresh workspace gives for each point.
TEST(CostModel, ReusesUnchangedPairsAndTableRowsAndAnswersAsAFreshWorkspace) {
  const Scene& scene = DefaultScene();
  const CostModel model(scene, Clearance(scene));
  auto kept = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  model.SelectGridRolls(x.data(), 12, kept.get());
  const int T = static_cast<int>(scene.trajectories.size());
  auto fresh_Q = [&](const std::vector<double>& v) {
    auto ws = model.MakeWorkspace();
    return model.Evaluate(v.data(), ws.get());
  };
  auto fresh_table = [&](std::vector<double> v) {
    auto ws = model.MakeWorkspace();
    const double Q = model.SelectGridRolls(v.data(), 12, ws.get());
    return std::make_pair(Q, v);
  };
  for (int step = 0; step < 8; ++step) {
    std::vector<double> y = x;
    switch (step % 4) {
      case 0:
        y[4 + step] += 0.05;
        break;  // one roll
      case 1:
        y[3] += 0.01;
        break;  // the second robot's base, along y
      case 2:
        y[0] -= 0.01, y[5] -= 0.1;
        break;
      case 3:
        break;  // nothing
    }
    EXPECT_EQ(model.Evaluate(y.data(), kept.get()), fresh_Q(y)) << "step " << step;
    EXPECT_EQ(model.EvaluateTrajectory(step % T, y.data(), kept.get()),
              model.EvaluateTrajectory(step % T, y.data(), model.MakeWorkspace().get()))
        << "step " << step;
    std::vector<double> z = y;
    const double table_Q = model.SelectGridRolls(z.data(), 12, kept.get());
    const auto [expected_Q, expected_z] = fresh_table(y);
    EXPECT_EQ(table_Q, expected_Q) << "step " << step;
    EXPECT_EQ(z, expected_z) << "step " << step;
    x = y;
  }
}

// Evaluate(x, bound): Q itself below the bound, a value in [bound, Q] at or above it; also
// where the links collide (the clearance term stops early) and with one workspace throughout.
TEST(CostModel, IsExactBelowTheBoundAndBetweenBoundAndQAbove) {
  const Scene& scene = DefaultScene();
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  const int T = static_cast<int>(scene.trajectories.size());
  std::vector<double> near = DefaultBases(scene);
  model.SelectGridRolls(near.data(), 12, ws.get());
  std::vector<double> colliding = near;
  colliding[0] += 0.25, colliding[3] -= 0.2;  // both bases towards the head: links meet
  int stopped = 0;
  for (const std::vector<double>& x : {near, colliding}) {
    const double Q = model.Evaluate(x.data(), ws.get());
    const double Q0 = Q - scene.weights.k_clearance * model.LastBreakdown(*ws).clearance;
    ASSERT_LT(Q, model.infeasible_offset());
    if (x == colliding) {
      ASSERT_GT(Q - Q0, 1.0) << "the links do not collide there";
    }
    for (const double bound : {HUGE_VAL, Q + 1.0, Q + 1e-9, Q, Q - 1e-9, Q - 0.01, 0.5 * (Q + Q0),
                               Q0 + 1e-6, Q0 - 0.5}) {
      const double v = model.Evaluate(x.data(), ws.get(), bound);
      if (Q < bound) {
        EXPECT_EQ(v, Q) << "bound " << bound;
      } else {
        EXPECT_GE(v, bound);
        EXPECT_LE(v, Q);
        stopped += v < Q;
      }
      for (int i = 0; i < T; i += 3) {
        const double Q_i = model.EvaluateTrajectory(i, x.data(), model.MakeWorkspace().get());
        const double b = Q_i - 0.3 * (Q - bound);
        const double v_i = model.EvaluateTrajectory(i, x.data(), ws.get(), b);
        if (Q_i < b) {
          EXPECT_EQ(v_i, Q_i);
        } else {
          EXPECT_GE(v_i, b);
          EXPECT_LE(v_i, Q_i);
        }
      }
    }
    // The unbounded answer is unchanged by the bounded ones before it.
    EXPECT_EQ(model.Evaluate(x.data(), ws.get()), Q);
  }
  EXPECT_GT(stopped, 0) << "no evaluation stopped early: the test does not reach the bound";
}

TEST(SelectGridRolls, FindsTheBestGridCombinationOfEachTrajectory) {
  ExpectBestPerTrajectory(DefaultScene(), 8, DefaultBases(DefaultScene()));
}

TEST(SelectGridRolls, FindsTheBestGridCombinationWithoutTheClearanceTerm) {
  Scene scene = DefaultScene();
  scene.weights.k_clearance = 0.0;
  ExpectBestPerTrajectory(scene, 8, DefaultBases(scene));
}

// Three robots: every combination of the finer grid they are given (RollGrid) is searched, and
// since that grid holds the coarse one's rolls, no trajectory scores worse on it.
TEST(SelectGridRolls, SearchesEveryCombinationOfThreeRobotsOnTheirFinerGrid) {
  const Scene scene = LoadScene(testing::DataPath("scenes/three_robots.yaml"));
  const int grid = RollGrid(scene);
  ASSERT_EQ(grid, 24);
  ASSERT_LE(grid * grid * grid, CostModel::kMaxRollCombinations);
  // Bases near the scene's plan with 12 rolls (guide, instrument, assistant).
  std::vector<double> x(NumVariables(scene), 0.0);
  const double bases[] = {-0.18, -0.71, -0.12, 0.66, -0.61, -0.02};
  std::copy(std::begin(bases), std::end(bases), x.begin());
  ExpectBestPerTrajectory(scene, grid, x, {7});  // T8, the deepest: brute force over 13824.
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> coarse = x, fine = x;
  const double coarse_score = model.SelectGridRolls(coarse.data(), 12, ws.get());
  const double fine_score = model.SelectGridRolls(fine.data(), grid, ws.get());
  for (int i = 0; i < static_cast<int>(scene.trajectories.size()); ++i) {
    const double coarse_Q = model.EvaluateTrajectory(i, coarse.data(), ws.get());
    EXPECT_LE(model.EvaluateTrajectory(i, fine.data(), ws.get()), coarse_Q + 1e-12 * coarse_Q)
        << "trajectory " << i;
  }
  EXPECT_LT(fine_score, coarse_score);  // And here strictly better: the tools clash less.
}

TEST(SelectGridRolls, FindsTheBestSharedRollsOnQItself) {
  // One roll per robot: the table's score is Q, exactly, and no grid combination beats it.
  Scene scene = DefaultScene();
  scene.options.roll = RollMode::kPerRobot;
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  const int grid = 10;
  const double score = model.SelectGridRolls(x.data(), grid, ws.get());
  const double Q = model.Evaluate(x.data(), ws.get());
  EXPECT_NEAR(score, Q, 1e-12 * Q);
  std::vector<double> trial = x;
  for (int a = 0; a < grid; ++a) {
    for (int b = 0; b < grid; ++b) {
      trial[4] = GridRoll(a, grid), trial[5] = GridRoll(b, grid);
      ASSERT_GE(model.Evaluate(trial.data(), ws.get()), Q - 1e-12 * Q) << a << " " << b;
    }
  }
}

TEST(SelectGridRolls, SweepsCoordinatesWhenThereAreTooManyCombinations) {
  const Scene scene = LoadScene(testing::DataPath("scenes/three_robots.yaml"));
  ASSERT_EQ(scene.robots.size(), 3u);
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x(NumVariables(scene), 0.0);
  for (int r = 0; r < 3; ++r) {
    const Bounds& b = scene.RobotBounds(r);
    x[2 * r] = 0.5 * (b.x_min + b.x_max), x[2 * r + 1] = 0.5 * (b.y_min + b.y_max);
  }
  const int grid = 28;  // 28^3 > kMaxRollCombinations
  ASSERT_GT(grid * grid * grid, CostModel::kMaxRollCombinations);
  std::vector<double> start = x;  // rolls 0: where the sweeps begin
  const double score = model.SelectGridRolls(x.data(), grid, ws.get());
  const int T = static_cast<int>(scene.trajectories.size());
  double mean = 0.0;
  for (int i = 0; i < T; ++i) {
    const double chosen = model.EvaluateTrajectory(i, x.data(), ws.get());
    mean += chosen / T;
    EXPECT_LE(chosen, model.EvaluateTrajectory(i, start.data(), ws.get()));
  }
  EXPECT_NEAR(score, mean, 1e-12 * mean);
}

TEST(SearchRolls, GlobalThenLocalNeverWorsensAndLocalKeepsTheBases) {
  const Scene& scene = DefaultScene();
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  std::vector<double> x = DefaultBases(scene);
  RollSearchCount count;
  SearchRolls(model, ws.get(), RollSearchScope::kGlobal, &x, &count);
  EXPECT_EQ(count.evaluations, RollGrid(scene));
  EXPECT_GT(count.trajectory_evaluations, 0);
  std::vector<double> grid_only = DefaultBases(scene);
  model.SelectGridRolls(grid_only.data(), RollGrid(scene), ws.get());
  const int T = static_cast<int>(scene.trajectories.size());
  for (int i = 0; i < T; ++i) {
    EXPECT_LE(model.EvaluateTrajectory(i, x.data(), ws.get()),
              model.EvaluateTrajectory(i, grid_only.data(), ws.get()));
  }
  const std::vector<double> before = x;
  SearchRolls(model, ws.get(), RollSearchScope::kLocal, &x, &count);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(x[j], before[j]);
  for (int i = 0; i < T; ++i) {
    EXPECT_LE(model.EvaluateTrajectory(i, x.data(), ws.get()),
              model.EvaluateTrajectory(i, before.data(), ws.get()));
  }
}

TEST(SearchRolls, KeepsToItsBudgetPerRollAndEvaluatesItsStartOnce) {
  const Scene& scene = DefaultScene();
  const CostModel model(scene, Clearance(scene));
  auto ws = model.MakeWorkspace();
  const int T = static_cast<int>(scene.trajectories.size());
  const int n = model.num_robots();
  std::vector<double> start = DefaultBases(scene);
  model.SelectGridRolls(start.data(), RollGrid(scene), ws.get());
  for (const int per_roll : {2, 6, kRollEvaluationsPerRoll}) {
    SCOPED_TRACE(per_roll);
    std::vector<double> x = start;
    RollSearchCount count;
    SearchRolls(model, ws.get(), RollSearchScope::kLocal, &x, &count, nullptr, per_roll);
    // Per trajectory: its start once, then at most per_roll * n calls of Nelder-Mead, whose
    // first (the start again) is not evaluated.
    EXPECT_LE(count.trajectory_evaluations, T * per_roll * n);
    EXPECT_GT(count.trajectory_evaluations, T * (n + 1));
    EXPECT_EQ(count.evaluations, 0);
    for (int i = 0; i < T; ++i) {
      EXPECT_LE(model.EvaluateTrajectory(i, x.data(), ws.get()),
                model.EvaluateTrajectory(i, start.data(), ws.get()));
    }
  }
}

}  // namespace
}  // namespace roboplace::planner
