// Workspace hulls and floor regions: the hull holds every reachable wrist centre, the regions
// are necessary conditions (every feasible base lies in them), and starts sampled inside them
// are feasible far more often than uniform ones.
#include "roboplace/planner/workspace_hull.h"

#include <gtest/gtest.h>

#include <random>

#include "roboplace/core/kinematics.h"
#include "roboplace/planner/cost.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

// The paper's setting on the shipped phantom, robots and tools (one roll per robot, 6 variables,
// no clearance term): tests/planner/data/dual_kr6_per_robot.yaml. Its floor regions are the
// shipped default's (same robots, bases, bounds and trajectories).
const Scene& PaperScene() {
  static const Scene scene =
      LoadScene(testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"));
  return scene;
}

TEST(WristHull, ContainsTheWristCentresOfRandomConfigurations) {
  const Robot& robot = *PaperScene().robots[0].robot;
  const WristHull hull = ComputeWristHull(robot);
  EXPECT_GT(hull.normals.size(), 100u);
  EXPECT_EQ(hull.normals.size(), hull.offsets.size());
  std::mt19937 rng{42};
  KinematicState state;
  int inside = 0;
  for (int trial = 0; trial < 500; ++trial) {
    ForwardKinematics(robot, testing::RandomJoints(robot, rng), &state);
    inside += hull.Contains(state.p_BJ[4], 0.02);
  }
  EXPECT_GE(inside, 495);  // sampled hull: a fringe of 2 cm covers all but the rarest
  EXPECT_FALSE(hull.Contains(Vector3(2.0, 0, 0.4)));
  for (const Vector3& n : hull.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  // Deterministic.
  EXPECT_EQ(ComputeWristHull(robot).vertices, hull.vertices);
}

TEST(FloorRegion, HasAreaCentroidAndSamplesInside) {
  FloorRegion square;
  square.polygon = {Vector2(0, 0), Vector2(2, 0), Vector2(2, 1), Vector2(0, 1)};
  EXPECT_DOUBLE_EQ(square.Area(), 2.0);
  EXPECT_NEAR((square.Centroid() - Vector2(1, 0.5)).norm(), 0.0, 1e-15);
  EXPECT_TRUE(square.Contains(Vector2(1.5, 0.5)));
  EXPECT_FALSE(square.Contains(Vector2(2.5, 0.5)));
  std::mt19937_64 rng(1);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(square.Contains(square.Sample(rng)));
  FloorRegion empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.Area(), 0.0);
}

TEST(FloorRegions, HoldEveryFeasibleBase) {
  const Scene& scene = PaperScene();
  const std::vector<FloorRegion> regions = ComputeFloorRegions(scene);
  ASSERT_EQ(regions.size(), 2u);
  for (const FloorRegion& region : regions) {
    ASSERT_FALSE(region.empty());
    const Bounds& b = scene.RobotBounds(region.robot);
    for (const Vector2& p : region.polygon) {
      EXPECT_GE(p.x(), b.x_min - 1e-12);
      EXPECT_LE(p.x(), b.x_max + 1e-12);
      EXPECT_GE(p.y(), b.y_min - 1e-12);
      EXPECT_LE(p.y(), b.y_max + 1e-12);
    }
  }
  // Every base position of a grid over the bounds from which the robot executes all its
  // trajectories (the other robot and the rolls held at a good placement) lies in its region, up
  // to the hull's sampling fringe.
  const CostModel model(scene);
  auto ws = model.MakeWorkspace();
  // The scene's plan (seed 1), rounded, as FeasiblePoint() in cost_test.cc.
  const std::vector<double> good = {-0.25, -0.70, -0.19, 0.67, 0.61, 0.79};
  int feasible = 0;
  for (int r = 0; r < 2; ++r) {
    FloorRegion grown = regions[r];
    const Vector2 c = grown.Centroid();
    for (Vector2& v : grown.polygon) v = c + (v - c) * 1.05 + (v - c).normalized() * 0.01;
    const Bounds& b = scene.RobotBounds(r);
    for (double x = b.x_min; x <= b.x_max; x += 0.03) {
      for (double y = b.y_min; y <= b.y_max; y += 0.03) {
        std::vector<double> v = good;
        v[2 * r] = x, v[2 * r + 1] = y;
        model.Evaluate(v.data(), ws.get());
        if (!model.LastBreakdown(*ws).feasible) continue;
        ++feasible;
        EXPECT_TRUE(grown.Contains(Vector2(x, y))) << "robot " << r << " at " << x << ", " << y;
      }
    }
  }
  EXPECT_GT(feasible, 20);
}

TEST(FloorRegions, MakeFeasibleStartsLikelierThanUniformOnes) {
  const Scene& scene = PaperScene();
  const std::vector<FloorRegion> regions = ComputeFloorRegions(scene);
  const CostModel model(scene);
  ASSERT_EQ(model.num_variables(), 6);
  auto ws = model.MakeWorkspace();
  std::mt19937_64 rng(7);
  int region_hits = 0, uniform_hits = 0;
  const int trials = 400;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<double> a(6), u(6);
    for (int r = 0; r < 2; ++r) {
      const Vector2 p = regions[r].Sample(rng);
      a[2 * r] = p.x(), a[2 * r + 1] = p.y();
      const Bounds& b = scene.RobotBounds(r);
      u[2 * r] = std::uniform_real_distribution<double>(b.x_min, b.x_max)(rng);
      u[2 * r + 1] = std::uniform_real_distribution<double>(b.y_min, b.y_max)(rng);
    }
    a[4] = u[4] = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    a[5] = u[5] = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    model.Evaluate(a.data(), ws.get());
    region_hits += model.LastBreakdown(*ws).feasible;
    model.Evaluate(u.data(), ws.get());
    uniform_hits += model.LastBreakdown(*ws).feasible;
  }
  EXPECT_GT(region_hits, 2 * uniform_hits);
}

}  // namespace
}  // namespace roboplace::planner
