// Dexterity maps: finite values over the grid, the planned base on (or next to) the best cell,
// and bad arguments rejected.
#include "roboplace/planner/dexterity_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "roboplace/planner/optimizer.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

TEST(DexterityMap, IsFiniteAndBestNearThePlannedBase) {
  const Scene scene = LoadScene(testing::DataPath("scenes/single_kr6.yaml"));
  const PlanResult plan = Plan(scene);
  ASSERT_EQ(plan.status, PlanStatus::kFeasible);
  DexterityMapOptions options;
  options.nx = 31;
  options.ny = 21;
  const DexterityMap map = ComputeDexterityMap(scene, plan.placement, options);
  ASSERT_EQ(map.values.size(), 31u * 21u);
  int feasible = 0;
  for (size_t k = 0; k < map.values.size(); ++k) {
    EXPECT_TRUE(std::isfinite(map.values[k]));
    feasible += map.feasible[k];
  }
  EXPECT_GT(feasible, 10);
  EXPECT_LT(feasible, static_cast<int>(map.values.size()));
  ASSERT_TRUE(map.any_feasible);
  // The optimizer's Q is no worse than the best cell, and the best cell lies near the base.
  EXPECT_LE(plan.cost.Q, map.best_value + 1e-9);
  const double cell = std::max((map.x_max - map.x_min) / 30, (map.y_max - map.y_min) / 20);
  EXPECT_LT((map.best_xy - plan.placement.base_xy[0]).norm(), 3 * cell);
  EXPECT_NEAR(map.Cell(30, 20).x(), map.x_max, 1e-12);

  options.value = DexterityValue::kMeanConditionNumber;
  const DexterityMap c_map = ComputeDexterityMap(scene, plan.placement, options);
  for (size_t k = 0; k < c_map.values.size(); ++k) {
    if (c_map.feasible[k]) {
      EXPECT_GE(c_map.values[k], 1.0);
    }
  }
}

TEST(DexterityMap, RejectsBadArguments) {
  const Scene scene = LoadScene(testing::DataPath("scenes/single_kr6.yaml"));
  Placement placement;
  placement.base_xy = {Vector2(0.1, -0.5)};
  placement.roll = {{0.0}};
  DexterityMapOptions options;
  options.robot = 1;
  EXPECT_THROW(ComputeDexterityMap(scene, placement, options), std::invalid_argument);
  options.robot = 0;
  options.nx = 1;
  EXPECT_THROW(ComputeDexterityMap(scene, placement, options), std::invalid_argument);
}

}  // namespace
}  // namespace roboplace::planner
