// Dexterity maps (the paper's conclusion): the objective over a grid of base positions of one
// robot, the other robots and every roll held at a given placement, for the report's heat maps.
//
// Each cell evaluates the scene's CostModel (with the FCL clearance term when the scene weights
// it, as Plan() does) with robot `robot` moved to the cell centre. The value is Q (kObjective) or
// that robot's mean normalized condition number c_r (kMeanConditionNumber); cells where some
// trajectory cannot be executed are marked infeasible and hold Q's finite infeasibility value
// (kObjective) or 0 (kMeanConditionNumber).
#pragma once

#include <vector>

#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

enum class DexterityValue { kObjective, kMeanConditionNumber };

struct DexterityMapOptions {
  int robot = 0;  ///< The robot whose base moves.
  int nx = 41;    ///< Cells along x (>= 2).
  int ny = 41;    ///< Cells along y (>= 2).
  /// Region of the grid, m in W; when x_min >= x_max the robot's bounds are used.
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  DexterityValue value = DexterityValue::kObjective;
};

struct DexterityMap {
  int robot = 0;
  int nx = 0, ny = 0;
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< Cell centres span this, m.
  DexterityValue value = DexterityValue::kObjective;
  std::vector<double> values;         ///< Row-major: values[iy * nx + ix]; always finite.
  std::vector<char> feasible;         ///< Same layout.
  Vector2 best_xy = Vector2::Zero();  ///< Cell centre with the lowest feasible value.
  double best_value = 0.0;
  bool any_feasible = false;

  /// Centre of cell (ix, iy) in W, m.
  Vector2 Cell(int ix, int iy) const;
  double At(int ix, int iy) const { return values[iy * nx + ix]; }
};

/// The map around `placement`. Throws std::invalid_argument on a bad robot index or grid size.
DexterityMap ComputeDexterityMap(const Scene& scene, const Placement& placement,
                                 const DexterityMapOptions& options = {});

}  // namespace roboplace::planner
