// The search's local solvers on their own, for the tests (internal to the planner): one local
// search from a given point, and the gradient Ceres sees. Plan() (optimizer.h) runs the same
// solvers inside its starts, hops and polish.
#pragma once

#include <vector>

#include "roboplace/planner/cost.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// One local search from x0 with the given solver (nelder-mead or ceres): returns the best x and
/// its Q; `evaluations` receives the evaluations used.
std::vector<double> LocalSearch(const CostModel& model, SolverKind solver,
                                const std::vector<double>& x0, int max_evaluations, double* Q,
                                int* evaluations);

/// Gradient of 0.5 |r|^2 = Q as Ceres computes it (numeric central differences of the residual
/// block, plus the auto-diff regularisation, which is zero at its reference point x_ref = x).
std::vector<double> CeresGradient(const CostModel& model, const std::vector<double>& x);

}  // namespace roboplace::planner
