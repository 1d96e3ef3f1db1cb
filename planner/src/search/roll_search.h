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

/// Grid rolls per robot of the global scope. One roll per robot must suit every trajectory (its
/// feasible window is the intersection of theirs, so narrower): 10 degree steps. One roll per
/// trajectory: 30 degree steps for one or two robots, 15 for three, whose tools crowd round each
/// entry. At 30 degrees nearly every combination of three makes two tools clash, so the grid's
/// best rolls scored far above the rolls refined from them and ranked the bases wrongly
/// (docs/method.md, "The parameters and why"). 24^3 combinations are within
/// CostModel::kMaxRollCombinations; with four robots or more even 12^N are not (coordinate
/// sweeps), and 12 is kept.
inline int RollGrid(const Scene& scene) {
  if (scene.options.roll == RollMode::kPerRobot) return 36;
  return scene.robots.size() == 3 ? 24 : 12;
}

enum class RollSearchScope {
  kGlobal,  ///< Grid, then Nelder-Mead from its best point.
  kLocal,   ///< Nelder-Mead from the rolls in x.
};

/// Nelder-Mead evaluations per roll searched, by default (the budget of SearchRolls).
inline constexpr int kRollEvaluationsPerRoll = 12;

struct RollSearchCount {
  int evaluations = 0;             ///< Of Q (a grid search counts as kRollGrid).
  int trajectory_evaluations = 0;  ///< Of some Q_i.
};

/// `evaluations_per_roll` bounds each Nelder-Mead: that many calls per roll it searches.
void SearchRolls(const CostModel& model, CostModel::Workspace* workspace, RollSearchScope scope,
                 std::vector<double>* x, RollSearchCount* count,
                 const std::atomic<bool>* cancel = nullptr,
                 int evaluations_per_roll = kRollEvaluationsPerRoll);

}  // namespace roboplace::planner
