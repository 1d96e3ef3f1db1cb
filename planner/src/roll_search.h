// The tool rolls for fixed bases (internal to the planner).
//
// With the bases fixed, the rolls of trajectory i (roll: per-trajectory) change Q only through
// Q_i (CostModel::EvaluateTrajectory), so they are searched one trajectory at a time, on Q_i:
// the best combination of kRollGrid rolls per robot (global scope, CostModel::SelectGridRolls),
// then Nelder-Mead from it or from x's rolls (local). Rolls shared by every trajectory (roll:
// per-robot) are searched the same way on Q itself. The bases in x are not changed. The local
// scope never makes Q_i (or Q) worse than at the rolls x came with.
#pragma once

#include <atomic>
#include <vector>

#include "roboplace/planner/cost.h"

namespace roboplace::planner {

/// Grid rolls per robot of the global scope: 30 degree steps when each trajectory has its own
/// rolls, 10 degree steps when one roll per robot must suit every trajectory (its feasible window
/// is the intersection of theirs, so narrower).
inline int RollGrid(const Scene& scene) {
  return scene.options.roll == RollMode::kPerRobot ? 36 : 12;
}

enum class RollSearchScope {
  kGlobal,  ///< Grid, then Nelder-Mead from its best point.
  kLocal,   ///< Nelder-Mead from the rolls in x.
};

struct RollSearchCount {
  int evaluations = 0;             ///< Of Q (a grid search counts as kRollGrid).
  int trajectory_evaluations = 0;  ///< Of some Q_i.
};

void SearchRolls(const CostModel& model, CostModel::Workspace* workspace, RollSearchScope scope,
                 std::vector<double>* x, RollSearchCount* count,
                 const std::atomic<bool>* cancel = nullptr);

}  // namespace roboplace::planner
